// pybind11 module sideslip._sideslip: binds facade.hpp only (numpy in, numpy out).
// The Python layer (python/sideslip/__init__.py) adds pandas, names and docs.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "facade.hpp"

namespace py = pybind11;
namespace f = sideslip::facade;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<double> to_vector(const DoubleArray& a, const char* name) {
  if (a.ndim() != 1) {
    throw f::InputError(std::string("inputs: '") + name + "' must be one-dimensional");
  }
  const double* p = a.data();
  return std::vector<double>(p, p + a.shape(0));
}

template <typename T>
py::array_t<T> to_array(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

f::Inputs make_inputs(const DoubleArray& t, const DoubleArray& speed, const DoubleArray& steering,
                      const DoubleArray& lateral_accel, const DoubleArray& yaw_rate,
                      const std::optional<DoubleArray>& beta_true) {
  f::Inputs in;
  in.t_s = to_vector(t, "t");
  in.speed_mps = to_vector(speed, "speed");
  in.steering_angle_rad = to_vector(steering, "steering");
  in.lateral_accel_mps2 = to_vector(lateral_accel, "lateral_accel");
  in.yaw_rate_radps = to_vector(yaw_rate, "yaw_rate");
  if (beta_true) in.beta_true_rad = to_vector(*beta_true, "beta_true");
  return in;
}

py::dict inputs_dict(const f::Inputs& in) {
  py::dict d;
  d["t_s"] = to_array(in.t_s);
  d["speed_mps"] = to_array(in.speed_mps);
  d["steering_angle_rad"] = to_array(in.steering_angle_rad);
  d["lateral_accel_mps2"] = to_array(in.lateral_accel_mps2);
  d["yaw_rate_radps"] = to_array(in.yaw_rate_radps);
  if (!in.beta_true_rad.empty()) d["beta_true_rad"] = to_array(in.beta_true_rad);
  return d;
}

py::dict rows_dict(const f::Rows& r) {
  py::dict d;
  d["beta_rad"] = to_array(r.beta_rad);
  d["yaw_rate_radps"] = to_array(r.yaw_rate_radps);
  d["beta_sigma_rad"] = to_array(r.beta_sigma_rad);
  d["status"] = to_array(r.status);
  return d;
}

f::EstimateOptions make_options(const std::string& estimator, std::size_t window,
                                std::optional<std::size_t> lag, const std::string& prior_mode,
                                bool use_float, std::optional<double> ay_offset_walk_mps2,
                                std::optional<double> tyre_mu,
                                std::optional<int> gauss_newton_iterations,
                                std::optional<double> road_mu) {
  f::EstimateOptions o;
  o.estimator = estimator;
  o.window = window;
  o.lag = lag;
  o.prior_mode = prior_mode;
  o.use_float = use_float;
  o.ay_offset_walk_mps2 = ay_offset_walk_mps2;
  o.tyre_mu = tyre_mu;
  o.gauss_newton_iterations = gauss_newton_iterations;
  o.road_mu = road_mu;
  return o;
}

py::tuple step_tuple(const f::StepResult& r) {
  return py::make_tuple(r.beta_rad, r.yaw_rate_radps, r.beta_sigma_rad, r.status, r.window_samples);
}

}  // namespace

PYBIND11_MODULE(_sideslip, m) {
  m.doc() = "sideslip native module (tools/host through python/src/facade.cpp)";
  const auto input_error = py::register_exception<f::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<f::CalibrationRefused>(m, "CalibrationRefused", input_error.ptr());

  py::class_<f::Vehicle>(m, "Vehicle")
      .def_static("from_file", &f::Vehicle::from_file, py::arg("path"))
      .def_static("from_toml_text", &f::Vehicle::from_toml, py::arg("text"), py::arg("label"))
      .def("to_toml", &f::Vehicle::to_toml)
      .def_property_readonly("name", &f::Vehicle::name)
      .def_property_readonly("sample_period_s", &f::Vehicle::sample_period_s);

  m.def(
      "load_dataset",
      [](const std::string& dir) {
        f::Inputs in;
        {
          py::gil_scoped_release nogil;
          in = f::load_dataset(dir);
        }
        return inputs_dict(in);
      },
      py::arg("dir"));

  m.def(
      "write_dataset",
      [](const std::string& dir, const DoubleArray& t, const DoubleArray& speed,
         const DoubleArray& steering, const DoubleArray& lateral_accel, const DoubleArray& yaw_rate,
         const std::optional<DoubleArray>& beta_true) {
        const f::Inputs in = make_inputs(t, speed, steering, lateral_accel, yaw_rate, beta_true);
        py::gil_scoped_release nogil;
        f::write_dataset(dir, in);
      },
      py::arg("dir"), py::arg("t"), py::arg("speed"), py::arg("steering"), py::arg("lateral_accel"),
      py::arg("yaw_rate"), py::arg("beta_true") = py::none());

  m.def(
      "estimate",
      [](const f::Vehicle& v, const DoubleArray& t, const DoubleArray& speed,
         const DoubleArray& steering, const DoubleArray& lateral_accel, const DoubleArray& yaw_rate,
         const std::string& estimator, std::size_t window, std::optional<std::size_t> lag,
         const std::string& prior_mode, bool use_float, std::optional<double> ay_offset_walk_mps2,
         std::optional<double> tyre_mu, std::optional<int> gauss_newton_iterations,
         std::optional<double> road_mu) {
        const f::Inputs in = make_inputs(t, speed, steering, lateral_accel, yaw_rate, std::nullopt);
        const f::EstimateOptions o =
            make_options(estimator, window, lag, prior_mode, use_float, ay_offset_walk_mps2,
                         tyre_mu, gauss_newton_iterations, road_mu);
        f::Rows rows;
        {
          // The drive runs without the GIL: other Python threads keep going.
          py::gil_scoped_release nogil;
          rows = f::estimate(v, in, o);
        }
        return rows_dict(rows);
      },
      py::arg("vehicle"), py::arg("t"), py::arg("speed"), py::arg("steering"),
      py::arg("lateral_accel"), py::arg("yaw_rate"), py::arg("estimator"), py::arg("window"),
      py::arg("lag"), py::arg("prior_mode"), py::arg("use_float"), py::arg("ay_offset_walk_mps2"),
      py::arg("tyre_mu"), py::arg("gauss_newton_iterations"), py::arg("road_mu"));

  m.def(
      "run_log",
      [](const f::Vehicle& v, const std::string& log_path, const std::string& dbc_path,
         const std::optional<std::string>& inputs_path, const std::string& estimator,
         std::size_t window, std::optional<std::size_t> lag, const std::string& prior_mode,
         bool use_float) {
        const f::EstimateOptions o =
            make_options(estimator, window, lag, prior_mode, use_float, std::nullopt, std::nullopt,
                         std::nullopt, std::nullopt);
        f::LogRun run;
        {
          py::gil_scoped_release nogil;
          run = f::run_log(v, log_path, dbc_path, inputs_path, o);
        }
        py::dict d = inputs_dict(run.inputs);
        d["rows"] = rows_dict(run.rows);
        d["stale_mask"] = to_array(run.stale_mask);
        d["estimate_state"] = to_array(run.estimate_state);
        d["frames"] = run.frames;
        d["format"] = run.format;
        py::dict counters;
        for (const auto& [name, value] : run.counters) counters[py::str(name)] = value;
        d["counters"] = counters;
        return d;
      },
      py::arg("vehicle"), py::arg("log_path"), py::arg("dbc_path"), py::arg("inputs_path"),
      py::arg("estimator"), py::arg("window"), py::arg("lag"), py::arg("prior_mode"),
      py::arg("use_float"));

  m.def(
      "match_log_rows",
      [](const DoubleArray& log_t, const DoubleArray& dataset_t) {
        f::LogRun run;
        run.inputs.t_s = to_vector(log_t, "log_t");
        f::Inputs d;
        d.t_s = to_vector(dataset_t, "dataset_t");
        d.speed_mps.assign(d.t_s.size(), 0.0);
        d.steering_angle_rad = d.speed_mps;
        d.lateral_accel_mps2 = d.speed_mps;
        d.yaw_rate_radps = d.speed_mps;
        return to_array(f::match_log_rows(run, d));
      },
      py::arg("log_t"), py::arg("dataset_t"));

  m.def(
      "format_csv",
      [](const DoubleArray& t, const DoubleArray& beta, const DoubleArray& yaw_rate,
         const DoubleArray& sigma, const py::array_t<std::uint32_t, py::array::forcecast>& status,
         const std::optional<DoubleArray>& beta_true) {
        f::Rows r;
        r.beta_rad = to_vector(beta, "beta_rad");
        r.yaw_rate_radps = to_vector(yaw_rate, "yaw_rate_radps");
        r.beta_sigma_rad = to_vector(sigma, "beta_sigma_rad");
        const std::uint32_t* s = status.data();
        r.status.assign(s, s + status.size());
        if (r.status.size() != r.beta_rad.size() || r.yaw_rate_radps.size() != r.beta_rad.size() ||
            r.beta_sigma_rad.size() != r.beta_rad.size()) {
          throw f::InputError("format_csv: columns differ in length");
        }
        const std::vector<double> bt =
            beta_true ? to_vector(*beta_true, "beta_true_rad") : std::vector<double>{};
        return f::format_csv(to_vector(t, "t_s"), r, bt);
      },
      py::arg("t"), py::arg("beta"), py::arg("yaw_rate"), py::arg("sigma"), py::arg("status"),
      py::arg("beta_true") = py::none());

  m.def(
      "calibrate",
      [](const f::Vehicle& v, const DoubleArray& t, const DoubleArray& speed,
         const DoubleArray& steering, const DoubleArray& lateral_accel, const DoubleArray& yaw_rate,
         double fit_fraction, std::optional<std::size_t> fit_rows, bool fit_noise,
         bool keep_stiffness, bool fit_offsets, bool fit_inertia, double validation_fraction,
         double road_mu, std::optional<double> max_rear_stiffness_raise) {
        const f::Inputs in = make_inputs(t, speed, steering, lateral_accel, yaw_rate, std::nullopt);
        f::CalibrateOptions o;
        o.fit_fraction = fit_fraction;
        o.fit_rows = fit_rows;
        o.fit_noise = fit_noise;
        o.keep_stiffness = keep_stiffness;
        o.fit_offsets = fit_offsets;
        o.fit_inertia = fit_inertia;
        o.validation_fraction = validation_fraction;
        o.road_mu = road_mu;
        o.max_rear_stiffness_raise = max_rear_stiffness_raise;
        std::optional<f::CalibrateResult> r;
        {
          py::gil_scoped_release nogil;
          r = f::calibrate(v, in, o);
        }
        py::dict report;
        for (const auto& [name, value] : r->report) report[py::str(name)] = value;
        return py::make_tuple(r->vehicle, r->rows_used, report);
      },
      py::arg("vehicle"), py::arg("t"), py::arg("speed"), py::arg("steering"),
      py::arg("lateral_accel"), py::arg("yaw_rate"), py::arg("fit_fraction"), py::arg("fit_rows"),
      py::arg("fit_noise"), py::arg("keep_stiffness"), py::arg("fit_offsets"),
      py::arg("fit_inertia"), py::arg("validation_fraction"), py::arg("road_mu"),
      py::arg("max_rear_stiffness_raise"));

  m.def("status_bits", &f::status_bits);
  m.attr("STATUS_INVALID_MASK") = f::status_invalid_mask();

  py::class_<f::Streaming>(m, "Streaming")
      .def(py::init([](const f::Vehicle& v, std::size_t window, const std::string& prior_mode) {
             return f::make_streaming(v, window, prior_mode);
           }),
           py::arg("vehicle"), py::arg("window"), py::arg("prior_mode"))
      .def(
          "step",
          [](f::Streaming& s, double speed, double steering, double lateral_accel,
             double yaw_rate) {
            return step_tuple(s.step(speed, steering, lateral_accel, yaw_rate));
          },
          py::arg("speed"), py::arg("steering"), py::arg("lateral_accel"), py::arg("yaw_rate"))
      .def(
          "at_lag",
          [](const f::Streaming& s, std::size_t lag) -> py::object {
            f::StepResult r;
            if (!s.at_lag(lag, &r)) return py::none();
            return step_tuple(r);
          },
          py::arg("lag"))
      .def_property_readonly("window", &f::Streaming::window);
}
