// The rig's objects as Python sees them: transfer functions (Cfb, the true plant, the
// prefilter), the basis Psi, the 3rd-order reference and the plant emulator, all built from a
// Config by the core's own constructors.
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ffrig/basis.hpp"
#include "ffrig/instruments.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/reference.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig::python {
namespace {

// The reference of a config, sampled: r and its derivatives (read-only views of its vectors).
struct Reference {
  ThirdOrderSetpoint setpoint;
  ReferenceSignals signals;
};

// The plant emulator and what it was built from.
struct Plant {
  TransferFunction transfer_function;
  PlantEmulator emulator;
};

py::array_t<std::complex<double>> complex_array(const std::vector<std::complex<double>>& v) {
  py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace

void bind_models(py::module_& m) {
  py::class_<TransferFunction>(m, "TransferFunction",
                               "A rational filter in q^-1, G = num(q^-1) / den(q^-1), den[0] = 1.")
      .def(py::init([](const py::object& num, const py::object& den) {
             return TransferFunction(Polynomial(to_vector(num, "num")),
                                     Polynomial(to_vector(den, "den")));
           }),
           py::arg("num"), py::arg("den") = std::vector<double>{1.0})
      .def_property_readonly(
          "num", [](const TransferFunction& g) { return copy_array(g.num().coefficients()); })
      .def_property_readonly(
          "den", [](const TransferFunction& g) { return copy_array(g.den().coefficients()); })
      .def_property_readonly("order", &TransferFunction::order)
      .def("poles", [](const TransferFunction& g) { return complex_array(g.poles()); })
      .def("zeros", [](const TransferFunction& g) { return complex_array(g.zeros()); })
      .def("max_pole_magnitude", &TransferFunction::max_pole_magnitude)
      .def("is_stable", &TransferFunction::is_stable)
      .def("dc_gain", &TransferFunction::dc_gain)
      .def("at", &TransferFunction::at, py::arg("z"), "Frequency response at the complex z.")
      .def("__repr__", [](const TransferFunction& g) {
        return "<ffrig.TransferFunction num " + describe(g.num()) + " den " + describe(g.den()) +
               ">";
      });

  py::class_<Basis>(m, "Basis", "The basis functions psi_i(q^-1); Cff(theta) = sum psi_i theta_i.")
      .def_property_readonly("names", &Basis::names)
      .def_property_readonly("units", &Basis::units,
                             "theta's unit per function (the config's unit, else from psi)")
      .def("__len__", &Basis::size)
      .def_property_readonly(
          "psi",
          [](const Basis& b) {
            py::list l;
            for (const auto& f : b.functions()) l.append(copy_array(f.psi.coefficients()));
            return l;
          },
          "FIR coefficients of each psi_i in q^-1")
      .def(
          "feedforward",
          [](const Basis& b, const py::object& theta) {
            return copy_array(b.feedforward(to_eigen(theta, "theta")).coefficients());
          },
          py::arg("theta"), "Cff(theta)'s FIR coefficients.")
      .def(
          "apply",
          [](const Basis& b, const py::object& x) {
            Eigen::MatrixXd out = basis_applied(b, to_vector(x, "x"));
            return py::array_t<double>({out.rows(), out.cols()},
                                       {static_cast<py::ssize_t>(sizeof(double)),
                                        static_cast<py::ssize_t>(sizeof(double)) * out.rows()},
                                       out.data());
          },
          py::arg("x"), "Psi x from rest: an N x n_theta array (m1's instrument for x = r).")
      .def("__repr__", [](const Basis& b) {
        std::string s = "<ffrig.Basis";
        for (const auto& n : b.names()) s += " " + n;
        return s + ">";
      });

  py::class_<Reference>(m, "Reference",
                        "The 3rd-order (jerk-limited) reference of a config, sampled at k Ts.")
      .def(py::init([](const py::object& config) {
             const ConfigPtr c = config_or_default(config);
             ThirdOrderSetpoint sp(c->rig.reference);
             ReferenceSignals s = sample_reference(sp, c->rig.Ts, c->rig.samples);
             return Reference{std::move(sp), std::move(s)};
           }),
           py::arg("config") = py::none())
      .def_property_readonly("Ts", [](const Reference& r) { return r.signals.Ts; })
      .def_property_readonly(
          "r",
          [](py::object self) {
            const auto& v = self.cast<const Reference&>().signals.r;
            return view_array(v.data(), v.size(), self);
          },
          "[m] position")
      .def_property_readonly(
          "v",
          [](py::object self) {
            const auto& v = self.cast<const Reference&>().signals.v;
            return view_array(v.data(), v.size(), self);
          },
          "[m/s] velocity")
      .def_property_readonly(
          "a",
          [](py::object self) {
            const auto& v = self.cast<const Reference&>().signals.a;
            return view_array(v.data(), v.size(), self);
          },
          "[m/s^2] acceleration")
      .def_property_readonly(
          "j",
          [](py::object self) {
            const auto& v = self.cast<const Reference&>().signals.j;
            return view_array(v.data(), v.size(), self);
          },
          "[m/s^3] jerk")
      .def_property_readonly(
          "s",
          [](py::object self) {
            const auto& v = self.cast<const Reference&>().signals.s;
            return view_array(v.data(), v.size(), self);
          },
          "[m/s^4] snap, sampled (j(k) - j(k-1)) / Ts")
      .def_property_readonly("end_time", [](const Reference& r) { return r.setpoint.end_time(); })
      .def_property_readonly("final_position",
                             [](const Reference& r) { return r.setpoint.final_position(); })
      .def(
          "at",
          [](const Reference& r, double t) {
            const SetpointState s = r.setpoint.at(t);
            return py::make_tuple(s.p, s.v, s.a, s.j);
          },
          py::arg("t"), "(p, v, a, j) at time t [s], exactly.");

  py::class_<Plant>(m, "Plant",
                    "The true system P with its noise v = H eps (the emulator ffrig-plant runs), "
                    "stepped sample by sample.")
      .def(py::init([](const py::object& config) {
             const ConfigPtr c = config_or_default(config);
             TransferFunction p = true_plant(c->rig);
             PlantEmulator e(p, c->rig.noise, c->rig.feedback, c->rig.seed, extended_plant(c->rig));
             return Plant{std::move(p), std::move(e)};
           }),
           py::arg("config") = py::none())
      .def_readonly("transfer_function", &Plant::transfer_function)
      .def(
          "begin_task",
          [](Plant& p, std::uint64_t task, std::uint64_t realization) {
            p.emulator.begin_task(task, realization);
          },
          py::arg("task"), py::arg("realization") = 0,
          "Rest state and the noise stream of (seed, realization, task).")
      .def(
          "respond", [](Plant& p, double u) { return p.emulator.respond(u); }, py::arg("u"),
          "y(k) for u(k).")
      .def(
          "respond_signal",
          [](Plant& p, const py::object& u) {
            const std::vector<double> in = to_vector(u, "u");
            py::array_t<double> y(static_cast<py::ssize_t>(in.size()));
            double* out = y.mutable_data();
            for (std::size_t k = 0; k < in.size(); ++k) out[k] = p.emulator.respond(in[k]);
            return y;
          },
          py::arg("u"), "y for a whole input signal (open loop), continuing from the state.")
      .def_property_readonly("last_eps", [](const Plant& p) { return p.emulator.last_eps(); });
}

}  // namespace ffrig::python
