#pragma once
// The one error type readers throw for bad input: it names the file (or packet/field) and says
// what was expected, so a user can fix the input. Readers never return partial results silently.
#include <stdexcept>
#include <string>

namespace galibr::drivers {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where + ": " + what), where_(where) {}
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

}  // namespace galibr::drivers
