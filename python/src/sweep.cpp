// ffrig.sweep: the parameter sweep (ffrig-sweep's engine, the Python package ffrig_sweep beside
// this module), here so that `import ffrig; ffrig.sweep(...)` is the same call as the program.
// The engine is Python (Dask schedules it); each of its tasks calls ffrig.run_study.
#include "bindings.hpp"

namespace ffrig::python {

void bind_sweep(py::module_& m) {
  m.def(
      "sweep",
      [](const py::args& args, const py::kwargs& kwargs) {
        return py::module_::import("ffrig_sweep").attr("sweep")(*args, **kwargs);
      },
      R"(A grid of studies on Dask distributed (ffrig-sweep; help(ffrig_sweep.sweep) for every
option): sweep(out, grid=["noise.lambda=1e-8,2.5e-8"], methods=None, realizations=200,
workers=2, scheduler=None, ...) runs ffrig.run_study once per cell into
out/cells/<key>=<value>[,...]/ (cells already written are not run again), writes
out/results.csv, results.json and the figures, and returns {"rows": the table (one dict per
cell, method and parameter: std, theory_std, bias, coverage, seconds, ...), "ran": the cells
run now, "already_written": those found written, "figures": the PNG paths}.)");
}

}  // namespace ffrig::python
