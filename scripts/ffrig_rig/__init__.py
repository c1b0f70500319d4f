"""ffrig_rig: the lab workflow behind `scripts/rig` (installed as `ffrig-rig`), one job a module.

  layout     where the programs, the data and the sessions are (checkout or installed tree)
  errors     RigError, say(), run(): how the launcher talks and fails
  bus        the rig's bus: a network namespace, one per host on a bridge, or the host's network
  session    a session folder and its config (rig.toml: the --config file with the overrides)
  origins    a process's error in the session's rig.toml, shown at the user's own file and line
  processes  starting, waiting for and stopping the rig's programs; the build
  report     session.json (made by ffrig-report from the folder) and its figures
  outcome    the updates' warnings and failures on the console; the exit code
  demo       `demo`: one session end to end
  lifecycle  `up`, `down`, `status`
  tools      `spy`, `replay`
  offline    `tune`, `compare`: a logged task re-tuned by ffrig-tuner --log
  cli        the command line
"""
