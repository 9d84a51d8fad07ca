// The OpenGL backends: EGL (Mesa's surfaceless platform here, llvmpipe) draws the same pixels as
// OSMesa, both live in one process without their entry points crossing, and render.backend is
// read and checked like every scene key.
#include <gtest/gtest.h>

#include <string>

#include "silbench/core/errors.h"
#include "silbench/sim/render/gl_context.h"
#include "silbench/sim/render/gltf_asset.h"
#include "silbench/sim/render/renderer.h"
#include "silbench/sim/tube_bench_rig.h"
#include "test_util.h"

namespace silbench::sim {
namespace {

using silbench::testing::LoadBench;

TEST(GlBackendTest, NamesRoundTripAndUnknownWordsAreRefused) {
  for (render::GlBackend b :
       {render::GlBackend::kAuto, render::GlBackend::kOsMesa, render::GlBackend::kEgl}) {
    render::GlBackend parsed = render::GlBackend::kAuto;
    ASSERT_TRUE(render::ParseGlBackend(render::GlBackendName(b), &parsed));
    EXPECT_EQ(parsed, b);
  }
  render::GlBackend parsed = render::GlBackend::kOsMesa;
  EXPECT_FALSE(render::ParseGlBackend("vulkan", &parsed));
  EXPECT_EQ(parsed, render::GlBackend::kOsMesa);
}

TEST(GlBackendTest, SceneKeySelectsTheBackendAndNamesTheAllowedWords) {
  EXPECT_EQ(LoadBench().rig.gl_backend, render::GlBackend::kAuto);
  EXPECT_EQ(LoadBench({"render.backend=egl"}).rig.gl_backend, render::GlBackend::kEgl);
  EXPECT_EQ(LoadBench({"render.backend=osmesa"}).rig.gl_backend, render::GlBackend::kOsMesa);
  try {
    LoadBench({"render.backend=vulkan"});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "render.backend");
    const std::string what = e.what();
    for (const char* word : {"auto", "osmesa", "egl"}) {
      EXPECT_NE(what.find(word), std::string::npos) << what;
    }
  }
  EXPECT_THROW(LoadBench({"render.backnd=egl"}), InputError);
}

TEST(GlBackendTest, EachBackendSaysWhatItIs) {
  const std::string osmesa = render::CreateGlContext(render::GlBackend::kOsMesa)->Description();
  EXPECT_EQ(osmesa.rfind("OSMesa: ", 0), 0u) << osmesa;
  const std::string egl = render::CreateGlContext(render::GlBackend::kEgl)->Description();
  EXPECT_EQ(egl.rfind("EGL (", 0), 0u) << egl;
  // A GL 3.3+ core context in both.
  EXPECT_NE(osmesa.find("Core Profile"), std::string::npos) << osmesa;
  EXPECT_NE(egl.find("Core Profile"), std::string::npos) << egl;
  if (!render::EglGpuAvailable()) {
    // Without a GPU, EGL is Mesa's surfaceless platform and auto stays with OSMesa.
    EXPECT_NE(egl.find("(surfaceless)"), std::string::npos) << egl;
    EXPECT_EQ(render::CreateGlContext(render::GlBackend::kAuto)->BackendName(), "osmesa");
  }
}

bool SameFrame(const RigFrame& a, const RigFrame& b) {
  return a.sensor.rgb.data == b.sensor.rgb.data && a.sensor.depth.data == b.sensor.depth.data &&
         a.truth.ids.data == b.truth.ids.data && a.sensor.exposure_s == b.sensor.exposure_s;
}

// The default scene (blur, lens, imager and depth noise, shadows on) through both backends,
// frame by frame and interleaved in one process, with each blur method: on llvmpipe the bytes are
// the same.
TEST(GlBackendTest, EglOnLlvmpipeRendersTheBytesOfOsMesa) {
  if (render::EglGpuAvailable()) GTEST_SKIP() << "a GPU draws other pixels than llvmpipe";
  for (const char* blur : {"fast", "integrate"}) {
    silbench::bench::TubeBenchConfig c = LoadBench({"targets.first_x=-0.9", "lighting.shadows=true",
                                                    std::string("camera.motion_blur=") + blur});
    c.rig.gl_backend = render::GlBackend::kOsMesa;
    TubeBenchRig osmesa(c.rig, c.seed);
    c.rig.gl_backend = render::GlBackend::kEgl;
    TubeBenchRig egl(c.rig, c.seed);
    EXPECT_EQ(osmesa.RendererDescription().rfind("OSMesa", 0), 0u);
    EXPECT_EQ(egl.RendererDescription().rfind("EGL", 0), 0u);
    int with_tube = 0;
    for (int i = 0; i < 6; ++i) {
      const RigFrame a = osmesa.NextFrame();
      const RigFrame b = egl.NextFrame();
      EXPECT_TRUE(SameFrame(a, b)) << blur << " frame " << i;
      with_tube += !a.truth.objects.empty();
    }
    EXPECT_GT(with_tube, 0);
    EXPECT_TRUE(c.rig.camera.motion_blur);
    EXPECT_EQ(osmesa.BlurSubframes() > 1, std::string(blur) == "integrate");
  }
}

}  // namespace
}  // namespace silbench::sim
