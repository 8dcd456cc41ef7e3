#pragma once
// The target set as JSON (docs/biofeedback.md), read with errors that name the field
// ("targets[1].radius_mm: a number > 0, found -2") and written back in the same shape.
// A path target's recorded trajectory is not read here (no I/O in the core): its file and sensor
// are kept, and the daemon fills TrajectoryPath::t_s / centre_mm from the file.
#include <stdexcept>
#include <string>

#include "server/core/targets/target_set.hpp"

namespace emalive::core {

class TargetSetError : public std::runtime_error {
 public:
  TargetSetError(const std::string& origin, const std::string& field, const std::string& expected,
                 const std::string& found);
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// `origin` names the file or message in errors.
TargetSet targetSetFromJson(const std::string& text, const std::string& origin);
std::string targetSetToJson(const TargetSet& set);  // compact, one line
std::string targetToJson(const Target& target);     // one target, as in the set

}  // namespace emalive::core
