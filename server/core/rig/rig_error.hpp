#pragma once
// The error thrown when a rig cannot be built or bound (bad description, uncovered vertex, ...).
// Only set-up code throws it; Rig::evaluate never throws.
#include <stdexcept>
#include <string>

namespace emalive::core::rig {

class RigError : public std::runtime_error {
 public:
  explicit RigError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace emalive::core::rig
