#pragma once
// What eval and eval --holdout share about scenes.
// Scenes evaluated by `jobs` worker threads (eval and eval --holdout): each worker takes the
// next scene index; results go to per-index slots, so the output order never depends on
// the schedule. The first failing scene in list order is rethrown after all have run.
#include <algorithm>
#include <atomic>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/dataset_spec.hpp"

namespace probgrasp::eval::detail {

template <class Body>
void forEachScene(size_t scenes, int jobs, const Body& body) {
  std::vector<std::exception_ptr> errors(scenes);
  std::atomic<size_t> next{0};
  const auto worker = [&] {
    for (size_t i = next++; i < scenes; i = next++) {
      try {
        body(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(scenes)));
  std::vector<std::thread> threads;
  for (int j = 1; j < n; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

/// The value of `key` in a dataset spec ("" when absent or the spec does not parse).
inline std::string specParam(const std::string& spec, const std::string& key) {
  try {
    return io::parseDatasetSpec(spec).get(key, "");
  } catch (const Error&) {
    return "";
  }
}

}  // namespace probgrasp::eval::detail
