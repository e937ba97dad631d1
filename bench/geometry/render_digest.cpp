// Prints FNV-1a digests of everything the renderer outputs, to prove that a speed change
// keeps the renders bit-identical: run the binary built before and after the change and
// compare the lines (`diff`). Covers the benchmark scene from 24 views in every ray mode
// at both resolutions (all five channels) and the synth:bin generator (exact renders and
// both noisy recordings, full and low fill, half and full resolution).
//   render_digest            # everything (about a minute on one core)
//   render_digest --quick    # the benchmark scene only
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench_scene.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/synth/bin_scene.hpp"

namespace {

using namespace probgrasp;
using namespace probgrasp::geometry;

struct Fnv {
  std::uint64_t h = 1469598103934665603ULL;
  void add(const void* data, size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  }
  template <typename T>
  void image(const Image<T>& im) {
    add(im.data(), im.size() * sizeof(T));
  }
};

void addView(Fnv& f, const RenderedView& v) {
  f.image(v.depth);
  f.image(v.normal_C);
  f.image(v.object_id);
  f.image(v.material);
  f.image(v.incidence_rad);
}

void benchScene() {
  const Renderer::RayMode modes[] = {Renderer::RayMode::kSingle, Renderer::RayMode::kPacket4,
                                     Renderer::RayMode::kPacket8, Renderer::RayMode::kPacket16};
  Renderer r;
  for (const auto& m : bench::binScene().placed) r.add(m);
  r.build();
  for (int res = 0; res < 2; ++res) {
    for (int mode = 0; mode < 4; ++mode) {
      r.setRayMode(modes[mode]);
      Fnv f;
      for (int i = 0; i < 24; ++i) {
        const Transform T = bench::lookAtBin(0.5 + 0.05 * (i % 7), 0.1 * (i % 9), 0.7 * i);
        addView(f, r.render(bench::benchCamera(res), T, i % 5 == 4 ? 0.8 : 100.0));
      }
      std::printf("bench scene res %d mode %d: %016llx\n", res, mode, static_cast<unsigned long long>(f.h));
    }
  }
}

void synthBin(synth::Fill fill, bool full_res) {
  synth::BinSceneParams p;
  p.fill = fill;
  p.full_resolution = full_res;
  std::vector<DepthImage> exact;
  const io::RobiSceneData data = synth::generateBinScene(p, &exact);
  Fnv e, n, g;
  for (const auto& d : exact) e.image(d);
  for (const auto& fr : data.frames) n.image(fr.depth);
  for (const auto& fr : data.gt_frames) g.image(fr.depth);
  std::printf("%s: exact %016llx noisy %016llx sprayed %016llx\n", synth::canonicalBinSpec(p).c_str(),
              static_cast<unsigned long long>(e.h), static_cast<unsigned long long>(n.h),
              static_cast<unsigned long long>(g.h));
}

}  // namespace

int main(int argc, char** argv) {
  setThreadCount(1);
  benchScene();
  if (argc > 1 && std::strcmp(argv[1], "--quick") == 0) return 0;
  for (const bool full_res : {false, true}) {
    synthBin(synth::Fill::Full, full_res);
    synthBin(synth::Fill::Low, full_res);
  }
  return 0;
}
