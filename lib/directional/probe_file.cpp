#include "directional/probe_file.hpp"

#include <vector>

#include "io/h5.hpp"
#include "io/schema.hpp"
#include "io/schema_writer.hpp"
#include "io/state_file.hpp"

namespace lab {

namespace {

Tensor3 tensor(const H5Reader& r, const char* name) {
  const auto v = r.attr_doubles("/", name);
  Tensor3 t{};
  std::copy(v.begin(), v.end(), t.begin());
  return t;
}

}  // namespace

void write_probe_attributes(H5Writer& w, const ProbeRecord& p) {
  const ProbeResult& r = p.result;
  SchemaWriter o(w, schema(kProbeSchemaName));  // units and descriptions from the compiled-in schema
  auto tensor = [&](const char* path, const Tensor3& t) {
    o.put_attr(path, std::vector<double>(t.begin(), t.end()), {3, 3});
  };
  o.put_attr("/@probe_schema_version", int64_t{1});
  o.put_attr("/@theta", wrap_degrees(r.theta_deg));
  o.put_attr("/@magnitude", r.magnitude);
  o.put_attr("/@rate", p.rate);
  o.put_attr("/@probe_friction_angle", r.friction_deg);
  o.put_attr("/@stiffness_scale", p.stiffness_scale);
  tensor("/@initial_stress", r.initial_stress);
  tensor("/@dsigma", r.dsigma);
  tensor("/@dstrain", r.dstrain);
  o.put_attr("/@w2", second_order_work(r.dsigma, r.dstrain));
  o.put_attr("/@w2_normalized", normalized_second_order_work(r.dsigma, r.dstrain));
  o.put_attr("/@converged", int64_t{r.converged ? 1 : 0});
  o.put_attr("/@funb_tolerance", p.funb_tolerance);
  o.put_attr("/@funb", p.funb);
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
