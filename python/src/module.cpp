// The Python module `ffrig`: ffrig's estimator, in-process session and study with NumPy arrays
// in and out, over the same libraries (and so the same numbers) as the programs.
#include "bindings.hpp"

PYBIND11_MODULE(ffrig, m) {
  using namespace ffrig::python;
  m.doc() =
      "ffrig: data-driven iterative feedforward tuning (Boeren, Oomen, Steinbuch, ACC 2014).\n\n"
      "Config (load the TOML or build it from a dict), the reference, basis and plant objects,\n"
      "estimate_update (one update from arrays), read_task_log (a logged task), Session (the\n"
      "in-process session), run_study (the Monte Carlo study) and sweep (a grid of studies on\n"
      "Dask). Errors are ffrig.Error subclasses named after the C++ errors.";
  bind_errors(m);
  bind_config(m);
  bind_models(m);
  bind_estimator(m);
  bind_task_log(m);
  bind_mimo_session(m);
  bind_session(m);
  bind_study(m);
  bind_sweep(m);
}
