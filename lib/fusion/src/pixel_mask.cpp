// PixelMask names and PixelCounts (see pixel_mask.hpp).
#include "probgrasp/fusion/pixel_mask.hpp"

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"

namespace probgrasp::fusion {

PixelMask parsePixelMask(const std::string& text, const std::string& field) {
  if (text == "own") return PixelMask::Own;
  if (text == "common") return PixelMask::Common;
  throwUsageError(field, "expected common or own, got '" + text + "'");
}

std::string pixelMaskName(PixelMask m) { return m == PixelMask::Common ? "common" : "own"; }

PixelCounts& PixelCounts::operator+=(const PixelCounts& o) {
  total += o.total;
  no_depth += o.no_depth;
  below_min_depth += o.below_min_depth;
  beyond_max_depth += o.beyond_max_depth;
  no_normal += o.no_normal;
  beyond_max_incidence += o.beyond_max_incidence;
  sigma_unusable += o.sigma_unusable;
  return *this;
}

nlohmann::json PixelCounts::toJson() const {
  return {{"total", total},
          {"used", used()},
          {"no_depth", no_depth},
          {"rejected_total", rejected()},
          {"rejected",
           {{"below_min_depth", below_min_depth},
            {"beyond_max_depth", beyond_max_depth},
            {"no_normal", no_normal},
            {"beyond_max_incidence", beyond_max_incidence},
            {"sigma_unusable", sigma_unusable}}}};
}

}  // namespace probgrasp::fusion
