// The seep output (data-schema/seep-v1.schema, documented in
// data-schema/README.md): what seep adds to its state file. Units and
// descriptions come from the compiled-in schema.
#pragma once

#include "flow/seep.hpp"
#include "io/h5.hpp"

namespace lab {

constexpr const char* kSeepSchemaName = "seep-v1";

// The root attributes, /flow and, for a coupled run, /tracking.
void write_seep_output(H5Writer& w, const SeepSpec& spec, const SeepResult& r);

}  // namespace lab
