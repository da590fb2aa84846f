// The probe results in a probe output file: root attributes of a state file,
// schema data-schema/probe-v1.schema. One place writes and reads them.
#pragma once
#include <string>

#include "directional/envelope.hpp"

namespace lab {

class H5Writer;

constexpr const char* kProbeSchemaName = "probe-v1";

struct ProbeRecord {
  ProbeResult result;
  double rate = 0;             // Pa/s
  double stiffness_scale = 1;  // k_n^new / k_n
  double funb_tolerance = 0, funb = 0;
};

// Adds the probe attributes (W2 and W2n computed from dsigma and dstrain).
void write_probe_attributes(H5Writer& w, const ProbeRecord& p);

// Validates `path` as a state file with probe attributes and reads them.
ProbeRecord read_probe_record(const std::string& path);

}  // namespace lab
