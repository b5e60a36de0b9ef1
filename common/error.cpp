#include "common/error.h"

namespace hogel {
namespace {

std::string JoinDiagnostics(const std::vector<Diagnostic>& items) {
  std::string out;
  for (const Diagnostic& d : items) {
    if (!out.empty()) out += '\n';
    out += d.Format();
  }
  return out;
}

}  // namespace

std::string Diagnostic::Format() const {
  std::string out = file;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  return out + ": " + message;
}

void Diagnostics::Add(std::string file, int line, int column, std::string message) {
  items_.push_back({std::move(file), line, column, std::move(message)});
}

void Diagnostics::ThrowIfAny() const {
  if (!items_.empty()) throw InputError(items_);
}

InputError::InputError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(JoinDiagnostics(diagnostics)), items_(std::move(diagnostics)) {}

InputError::InputError(std::string file, std::string message)
    : InputError(std::vector<Diagnostic>{{std::move(file), 0, 0, std::move(message)}}) {}

}  // namespace hogel
