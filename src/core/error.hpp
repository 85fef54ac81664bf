// One exception type for every user-facing error: the message already says
// which file/key/value is wrong and what is allowed, so main() prints it as is.
#pragma once
#include <stdexcept>
#include <string>

namespace terron {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// Raised when the integration goes unstable; the run keeps its last checkpoint.
class InstabilityError : public Error {
 public:
  using Error::Error;
};

}  // namespace terron
