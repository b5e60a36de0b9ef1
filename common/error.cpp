#include "common/error.h"

#include "common/text.h"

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

std::vector<Diagnostic> OneLineEach(std::vector<Diagnostic> items) {
  for (Diagnostic& d : items) {
    d.file = OneLine(d.file, 400);
    d.message = OneLine(d.message);
  }
  return items;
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
  // One line each, of bounded length, whatever a library or a value put into it.
  items_.push_back({OneLine(file, 400), line, column, OneLine(message)});
}

void Diagnostics::ThrowIfAny() const {
  if (!items_.empty()) throw InputError(items_);
}

InputError::InputError(std::vector<Diagnostic> diagnostics)
    : InputError(OneLineEach(std::move(diagnostics)), 0) {}

InputError::InputError(std::vector<Diagnostic> diagnostics, int)
    : std::runtime_error(JoinDiagnostics(diagnostics)), items_(std::move(diagnostics)) {}

InputError::InputError(std::string file, std::string message)
    : InputError(std::vector<Diagnostic>{{std::move(file), 0, 0, std::move(message)}}) {}

}  // namespace hogel
