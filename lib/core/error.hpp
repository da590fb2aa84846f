// Errors that tools report as one line "error: ..." with a non-zero exit.
#pragma once
#include <stdexcept>
#include <string>

namespace lab {

// Bad input: a file, dataset, value or flag the user can fix. Messages name the
// file and dataset when there is one ("in.h5: /particles/radius: ...").
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace lab
