#pragma once
// Errors that m2r reports to its users.
#include <stdexcept>
#include <string>

namespace m2r {

/// Bad user input (a file, a flag, a value). The CLI maps it to exit code 2.
/// what() reads "FILE:LINE: message" (LINE omitted when unknown; FILE omitted for flags).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, const std::string& message)
      : std::runtime_error(format(file, line, message)), file_(std::move(file)), line_(line) {}
  explicit InputError(const std::string& message) : InputError("", 0, message) {}

  const std::string& file() const { return file_; }
  /// 1-based line number, 0 when unknown.
  int line() const { return line_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& message) {
    std::string s;
    if (!file.empty()) s += file + ":";
    if (line > 0) s += std::to_string(line) + ":";
    if (!s.empty()) s += " ";
    return s + message;
  }
  std::string file_;
  int line_;
};

}  // namespace m2r
