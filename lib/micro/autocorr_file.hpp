// The autocorr output file (data-schema/autocorr-v1.schema).
#pragma once
#include <string>

#include "io/state_file.hpp"
#include "micro/autocorrelation.hpp"

namespace lab::micro {

constexpr const char* kAutocorrSchemaName = "autocorr-v1";
constexpr const char* kAutocorrSchemaId = "granular-lab/autocorr";

struct AutocorrMeta {
  std::string source, phase;
  int64_t snapshot = 0, phase_particles = 0;
};

void write_autocorr(const std::string& path, const AutocorrResult& r, const AutocorrOptions& options,
                    const AutocorrMeta& meta, const Provenance& provenance);

}  // namespace lab::micro
