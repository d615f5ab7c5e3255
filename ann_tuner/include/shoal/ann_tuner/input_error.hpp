#pragma once
// One error policy for the tuner's inputs (STYLE.md): a malformed dataset.csv, model.json,
// design.csv or parameter vector is refused with an InputError whose message names the file,
// the line and the field; the CLIs turn it into exit code 2. Bugs are asserts, not this.
#include <stdexcept>
#include <string>

namespace shoal::ann_tuner {

inline constexpr int kInputErrorExitCode = 2;

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace shoal::ann_tuner
