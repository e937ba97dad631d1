#include "probgrasp/core/stage_timer.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <nlohmann/json.hpp>

namespace probgrasp {

void StageTimer::record(const std::string& stage, double milliseconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  samples_[stage].push_back(milliseconds);
}

StageTimer::Scope::Scope(StageTimer* timer, std::string stage)
    : timer_(timer), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}

StageTimer::Scope::~Scope() {
  if (timer_)
    timer_->record(stage_,
                   std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count());
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

nlohmann::json StageTimer::toJson() const {
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [stage, v] : samples_) {
    j[stage] = {{"count", v.size()},
                {"median_ms", quantile(v, 0.5)},
                {"p90_ms", quantile(v, 0.9)},
                {"total_ms", std::accumulate(v.begin(), v.end(), 0.0)}};
  }
  return j;
}

void StageTimer::merge(const StageTimer& other) {
  if (&other == this) return;
  std::scoped_lock lock(mutex_, other.mutex_);
  for (const auto& [stage, v] : other.samples_) samples_[stage].insert(samples_[stage].end(), v.begin(), v.end());
}

std::vector<double> StageTimer::samples(const std::string& stage) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = samples_.find(stage);
  return it == samples_.end() ? std::vector<double>{} : it->second;
}

}  // namespace probgrasp
