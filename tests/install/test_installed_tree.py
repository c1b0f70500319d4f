"""ffrig installed like a Debian program, checked from outside the checkout:
- `cmake --install` into a prefix, then the prefix moved elsewhere: no binary holds the source
  or build folder's path, and from an empty working directory the moved tree runs an in-process
  session, a study with its figures and a whole rig session (`ffrig-rig demo`, its own network
  namespace);
- a lab's own program (examples/stage_bridge) configures and builds against it with
  find_package(ffrig);
- `cpack -G DEB` builds the packages, with dependencies declared, the ffrig package under 20 MB
  (stripped programs, their symbols in ffrig-dbgsym, static archives in ffrig-dev only), and the
  programs of the `dpkg -x`-extracted package re-tune a task file of that session
  (`ffrig-tuner --log`), as
  does the Python module of the extracted python3-ffrig, to the same bits.
Needs root (ip netns). Environment: FFRIG_SOURCE_DIR, FFRIG_BUILD_DIR."""
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

SOURCE = os.path.realpath(os.environ["FFRIG_SOURCE_DIR"])
BUILD = os.path.realpath(os.environ["FFRIG_BUILD_DIR"])
failures = 0


def check(ok, what):
    global failures
    print(("ok      " if ok else "FAILED  ") + what, flush=True)
    failures += 0 if ok else 1
    return ok


def run(cmd, cwd, timeout=300, env=None):
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    if p.returncode != 0:
        print(f"--- {' '.join(cmd)} (exit {p.returncode})\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return p


# The environment of a user who has nothing of the checkout set.
env = {k: v for k, v in os.environ.items() if not k.startswith("FFRIG_")}
tmp = tempfile.mkdtemp(prefix="ffrig-install-")
try:
    staged, prefix, work = (os.path.join(tmp, d) for d in ("staged", "moved/prefix", "work"))
    os.makedirs(work)
    p = run(["cmake", "--install", BUILD, "--prefix", staged], cwd=tmp)
    check(p.returncode == 0, "cmake --install into a prefix")
    os.makedirs(os.path.dirname(prefix))
    shutil.move(staged, prefix)  # relocated: nothing may point back at where it was installed

    expected = ["bin/ffrig-plant", "bin/ffrig-controller", "bin/ffrig-logger", "bin/ffrig-tuner",
                "bin/ffrig-import", "bin/ffrig-export",
                "bin/ffrig-session", "bin/ffrig-study", "bin/ffrig-rig", "bin/ffrig-report",
                "bin/ffrig-config", "bin/ffrig-sweep", "share/ffrig/ffrig_rig/cli.py",
                "share/ffrig/paper.toml", "lib/python3/dist-packages/ffrig_sweep/engine.py",
                "share/ffrig/study_plots.py", "share/ffrig/schemas/index.schema.json",
                "share/java/ffrig_lcmtypes.jar",
                "include/ffrig_lcm/theta_update_t.hpp", "include/ffrig/estimator.hpp",
                "lib/cmake/ffrig/ffrigConfig.cmake", "lib/python3/dist-packages/ffrig.*.so"]
    missing = [f for f in expected
               if not glob.glob(os.path.join(prefix, f.replace("lib/", "lib*/")))]
    check(not missing, f"the installed tree holds programs, data, jar, headers, CMake package "
          f"(missing: {missing})")

    leaks = []
    for exe in glob.glob(os.path.join(prefix, "bin", "*")):
        data = open(exe, "rb").read()
        leaks += [f"{os.path.basename(exe)}: {d}" for d in (SOURCE, BUILD) if d.encode() in data]
    check(not leaks, f"no installed binary holds the source or build path ({leaks[:4]})")

    bin_dir = os.path.join(prefix, "bin")
    p = run([os.path.join(bin_dir, "ffrig-session"), "--tasks", "2"], cwd=work, env=env)
    check(p.returncode == 0 and "theta" in p.stdout,
          "the moved ffrig-session runs a session from another working directory")
    p = run([os.path.join(bin_dir, "ffrig-study"), "--realizations", "4", "--tasks", "2",
             "--methods", "m1,prop", "--out", "study"], cwd=work, env=env)
    figs = sorted(os.path.basename(f) for f in glob.glob(os.path.join(work, "study", "fig*.png")))
    check(p.returncode == 0 and len(figs) >= 3,
          f"the moved ffrig-study writes its results and figures ({figs})")

    session = os.path.join(work, "session")
    p = run([os.path.join(bin_dir, "ffrig-rig"), "demo", "--tasks", "2", "--session", session,
             "--netns", f"ffinst{os.getpid()}"], cwd=work, env=env, timeout=240)
    tasks = sorted(glob.glob(os.path.join(session, "task_*.lcmlog")))
    check(p.returncode == 0 and len(tasks) == 2,
          f"the moved ffrig-rig demo runs a rig session ({len(tasks)} task files; "
          f"last line {p.stdout.strip().splitlines()[-1:] if p.stdout.strip() else ''})")

    bridge = os.path.join(tmp, "bridge")
    p = run(["cmake", "-S", os.path.join(SOURCE, "examples", "stage_bridge"), "-B", bridge,
             f"-DCMAKE_PREFIX_PATH={prefix}"], cwd=tmp)
    if check(p.returncode == 0, "examples/stage_bridge configures with find_package(ffrig)"):
        p = run(["cmake", "--build", bridge, "-j2"], cwd=tmp)
        check(p.returncode == 0 and os.path.exists(os.path.join(bridge, "stage-bridge")),
              "examples/stage_bridge builds against the installed ffrig")

    pkg = os.path.join(tmp, "pkg")
    p = run(["cpack", "-G", "DEB", "--config", os.path.join(BUILD, "CPackConfig.cmake"),
             "-B", pkg], cwd=tmp, timeout=600)
    debs = {os.path.basename(d).split("_")[0]: d for d in glob.glob(os.path.join(pkg, "*.deb"))}
    if check(p.returncode == 0 and {"ffrig", "ffrig-dev"} <= set(debs),
             f"cpack -G DEB builds ffrig and ffrig-dev ({sorted(debs)})"):
        depends = run(["dpkg-deb", "-f", debs["ffrig"], "Depends"], cwd=tmp).stdout
        needed = ["libc6", "libstdc++6", "liblcm", "python3-matplotlib", "default-jre-headless",
                  "plplot-driver-cairo", "libplplot17",
                  "liblcm-java", "liblcm-bin"]
        check(all(n in depends for n in needed),
              f"the package declares shared-library and runtime dependencies ({depends.strip()})")
        # A sensible size: stripped programs, the debug symbols in ffrig-dbgsym, the static
        # archives in ffrig-dev only (unstripped, the package was 178 MB).
        size = os.path.getsize(debs["ffrig"])
        installed_kib = int(run(["dpkg-deb", "-f", debs["ffrig"], "Installed-Size"],
                                cwd=tmp).stdout.strip() or 0)
        check(size < 20e6, f"the ffrig package is under 20 MB ({size / 1e6:.1f} MB, "
              f"{installed_kib / 1024:.0f} MiB installed)")
        listing = run(["dpkg-deb", "-c", debs["ffrig"]], cwd=tmp).stdout
        archives = [line.split()[-1] for line in listing.splitlines() if line.endswith(".a")]
        check(not archives, f"no static archive in the ffrig package ({archives[:3]})")
        dev_listing = run(["dpkg-deb", "-c", debs["ffrig-dev"]], cwd=tmp).stdout
        check("libffrig_rig.a" in dev_listing, "the static archives are in ffrig-dev")
        extracted = os.path.join(tmp, "x")
        p = run(["dpkg", "-x", debs["ffrig"], extracted], cwd=tmp)
        tuner = os.path.join(extracted, "usr", "bin", "ffrig-tuner")
        sections = run(["readelf", "-S", "-W", tuner], cwd=tmp).stdout
        build_id = run(["readelf", "-n", tuner], cwd=tmp).stdout.split("Build ID:")[-1].split()
        check(".symtab" not in sections and ".debug_info" not in sections,
              "the packaged programs are stripped (ffrig-tuner: no .symtab, no .debug_info)")
        ddebs = glob.glob(os.path.join(pkg, "ffrig-dbgsym_*.ddeb"))
        if check(len(ddebs) == 1 and build_id, f"cpack -G DEB builds ffrig-dbgsym ({ddebs})"):
            want = f"./usr/lib/debug/.build-id/{build_id[0][:2]}/{build_id[0][2:]}.debug"
            dbg = run(["dpkg-deb", "-c", ddebs[0]], cwd=tmp).stdout
            check(want in dbg, f"ffrig-dbgsym holds ffrig-tuner's debug symbols ({want})")
        if check(p.returncode == 0 and os.path.exists(tuner), "dpkg -x of the package") and tasks:
            p = run([tuner, "--log", tasks[0], "--config", os.path.join(session, "rig.toml")],
                    cwd=work, env=env)
            try:
                update = json.loads(p.stdout)
            except json.JSONDecodeError:
                update = {}
            check(p.returncode == 0 and len(update.get("theta_next", [])) == 2,
                  f"the packaged ffrig-tuner --log re-tunes a task file ({p.stdout.strip()[:200]})")
            # python3-ffrig, extracted beside ffrig: the module re-tunes the same task file
            # through the rig's reader (the bus key of rig.toml) to the tuner's numbers exactly.
            if check("python3-ffrig" in debs, "cpack -G DEB builds python3-ffrig") and update:
                pdeps = run(["dpkg-deb", "-f", debs["python3-ffrig"], "Depends"], cwd=tmp).stdout
                check(all(n in pdeps for n in ("ffrig (= ", "python3-numpy", "python3 (<< ")),
                      f"python3-ffrig declares its dependencies ({pdeps.strip()})")
                run(["dpkg", "-x", debs["python3-ffrig"], extracted], cwd=tmp)
                site = os.path.join(extracted, "usr", "lib", "python3", "dist-packages")
                script = ("import ffrig, json, sys; c = ffrig.Config.load(sys.argv[2]); "
                          "u = ffrig.estimate_task(ffrig.read_task_log(sys.argv[1], c), config=c); "
                          "print(json.dumps([ffrig.__file__, u.theta_next.tolist(), "
                          "u.std.tolist()]))")
                p = run(["/usr/bin/python3", "-c", script, tasks[0],
                         os.path.join(session, "rig.toml")], cwd=work,
                        env=dict(env, PYTHONPATH=site))
                try:
                    where, theta, std = json.loads(p.stdout)
                except (json.JSONDecodeError, ValueError):
                    where, theta, std = "", [], []
                check(p.returncode == 0 and where.startswith(site)
                      and [x.hex() for x in theta] == [float(x).hex() for x in update["theta_next"]]
                      and [x.hex() for x in std] == [float(x).hex() for x in update["std"]],
                      f"the packaged module re-tunes the task file as the packaged tuner does "
                      f"({p.stdout.strip()[:200]})")
finally:
    shutil.rmtree(tmp, ignore_errors=True)

print(f"installed tree: {'all checks passed' if not failures else f'{failures} checks failed'}")
sys.exit(1 if failures else 0)
