"""The host's end of ffrig-view (`scripts/rig up|demo --view`): ffrig-view runs in the rig's
network namespace, where the host's browser cannot reach it, and serves on a Unix socket in the
session folder (a file: the same in every namespace, mode 0600: this user only); this relay,
in the host's namespace, accepts on ADDR:PORT and copies bytes both ways between each browser and
that socket. It reads nothing of what it copies (the token is checked by ffrig-view).

  python3 view_relay.py --listen 127.0.0.1:8750 --unix SESSION/view.sock [--ready-file F]"""
import argparse
import asyncio
import json
import os
import signal
import sys

MAX_CONNECTIONS = 64  # browsers and their requests at once; more wait in the listen backlog


async def pipe(reader, writer):
    try:
        while True:
            data = await reader.read(65536)
            if not data:
                break
            writer.write(data)
            await writer.drain()
    except (ConnectionError, OSError):
        pass
    finally:
        try:
            writer.close()
        except OSError:
            pass


async def serve(host, port, unix, ready_file):
    slots = asyncio.Semaphore(MAX_CONNECTIONS)

    async def handle(browser_r, browser_w):
        async with slots:
            try:
                view_r, view_w = await asyncio.open_unix_connection(unix)
            except OSError as e:
                print(f"view-relay: cannot reach ffrig-view at {unix}: {e}", file=sys.stderr,
                      flush=True)
                browser_w.close()
                return
            await asyncio.gather(pipe(browser_r, view_w), pipe(view_r, browser_w))

    server = await asyncio.start_server(handle, host, port, reuse_address=True)
    bound = server.sockets[0].getsockname()[1]
    if ready_file:
        tmp = ready_file + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"process": "view-relay", "pid": os.getpid(), "port": bound}, f)
        os.replace(tmp, ready_file)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, stop.set)
    async with server:
        await stop.wait()


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--listen", default="127.0.0.1:8750", help="ADDR:PORT on the host")
    p.add_argument("--unix", required=True, help="ffrig-view's Unix socket")
    p.add_argument("--ready-file", help="written (JSON: pid, port) once listening")
    a = p.parse_args()
    host, _, port = a.listen.rpartition(":")
    try:
        asyncio.run(serve(host.strip("[]") or "127.0.0.1", int(port), a.unix, a.ready_file))
    except OSError as e:
        print(f"view-relay: cannot listen on {a.listen}: {e}", file=sys.stderr, flush=True)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
