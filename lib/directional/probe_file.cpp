#include "directional/probe_file.hpp"

#include <vector>

#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/state_io.hpp"

namespace lab {

namespace {

void attr_with_unit(H5Writer& w, const std::string& name, double v, const char* unit) {
  w.attr("/", name, v);
  w.attr("/", name + "_unit", unit);
}

void tensor_with_unit(H5Writer& w, const std::string& name, const Tensor3& t, const char* unit) {
  w.attr("/", name, std::vector<double>(t.begin(), t.end()), {3, 3});
  w.attr("/", name + "_unit", unit);
}

Tensor3 tensor(const H5Reader& r, const char* name) {
  const auto v = r.attr_doubles("/", name);
  Tensor3 t{};
  std::copy(v.begin(), v.end(), t.begin());
  return t;
}

}  // namespace

void write_probe_attributes(H5Writer& w, const ProbeRecord& p) {
  const ProbeResult& r = p.result;
  w.attr("/", "probe_schema_version", int64_t{1});
  attr_with_unit(w, "theta", wrap_degrees(r.theta_deg), "deg");
  attr_with_unit(w, "magnitude", r.magnitude, "Pa");
  attr_with_unit(w, "rate", p.rate, "Pa/s");
  attr_with_unit(w, "probe_friction_angle", r.friction_deg, "deg");
  attr_with_unit(w, "stiffness_scale", p.stiffness_scale, "1");
  tensor_with_unit(w, "initial_stress", r.initial_stress, "Pa");
  tensor_with_unit(w, "dsigma", r.dsigma, "Pa");
  tensor_with_unit(w, "dstrain", r.dstrain, "1");
  attr_with_unit(w, "w2", second_order_work(r.dsigma, r.dstrain), "Pa");
  attr_with_unit(w, "w2_normalized", normalized_second_order_work(r.dsigma, r.dstrain), "1");
  w.attr("/", "converged", int64_t{r.converged ? 1 : 0});
  attr_with_unit(w, "funb_tolerance", p.funb_tolerance, "1");
  attr_with_unit(w, "funb", p.funb, "1");
}

ProbeRecord read_probe_record(const std::string& path) {
  H5Reader r(path);
  validate_state(r);
  validate_against_schema(r, kProbeSchemaName);
  ProbeRecord p;
  ProbeResult& q = p.result;
  q.source = path;
  q.theta_deg = r.attr_double("/", "theta");
  q.magnitude = r.attr_double("/", "magnitude");
  q.friction_deg = r.attr_double("/", "probe_friction_angle");
  q.initial_stress = tensor(r, "initial_stress");
  q.dsigma = tensor(r, "dsigma");
  q.dstrain = tensor(r, "dstrain");
  q.converged = r.attr_int64("/", "converged") == 1;
  p.rate = r.attr_double("/", "rate");
  p.stiffness_scale = r.attr_double("/", "stiffness_scale");
  p.funb_tolerance = r.attr_double("/", "funb_tolerance");
  p.funb = r.attr_double("/", "funb");
  return p;
}

}  // namespace lab
