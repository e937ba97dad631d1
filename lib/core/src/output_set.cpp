// Outputs committed together (output_set.hpp).
#include "probgrasp/core/output_set.hpp"

#include "probgrasp/core/error.hpp"

namespace fs = std::filesystem;

namespace probgrasp {
namespace {
thread_local OutputSet* t_current = nullptr;

fs::path normalised(const fs::path& p) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : a;
}
}  // namespace

OutputSet::OutputSet() : previous_(t_current) { t_current = this; }

OutputSet::~OutputSet() {
  if (t_current == this) t_current = previous_;
  // staged_ destroys its TemporaryPaths: uncommitted temporaries are removed.
}

OutputSet* OutputSet::current() { return t_current; }

void OutputSet::stage(const fs::path& target, TemporaryPath temporary) {
  const fs::path key = normalised(target);
  for (const auto& [t, tmp] : staged_)
    if (normalised(t) == key)
      throwUsageError(target.string(), "given for two outputs of one command (" + t.string() + ")");
  staged_.emplace_back(target, std::move(temporary));
}

void OutputSet::commit() {
  if (committed_) return;
  if (t_current == this) t_current = previous_;  // nothing more is staged here
  if (previous_) {                               // a nested set commits into the enclosing one
    for (auto& [target, tmp] : staged_) previous_->stage(target, std::move(tmp));
  } else {
    auto lock = lockAgainstInterrupt();
    for (auto& [target, tmp] : staged_) tmp.renameTo(target);
  }
  staged_.clear();
  committed_ = true;
}

}  // namespace probgrasp
