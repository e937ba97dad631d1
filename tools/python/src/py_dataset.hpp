#pragma once
#include <memory>
#include <string>

#include "probgrasp/core/sequence.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "py_common.hpp"

namespace probgrasp::python {

struct PyDataset {
  explicit PyDataset(const std::string& text);
  std::shared_ptr<DepthFrame> frame(long long i) const;
  io::DatasetSpec spec;
  std::unique_ptr<Sequence> seq;
};

py::dict intrinsicsDict(const Intrinsics& k);

}  // namespace probgrasp::python
