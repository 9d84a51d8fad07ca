#include "error_source_schema.h"

namespace silbench::bench {

void ReadAutoExposure(YamlReader& r, const YAML::Node& n, sim::render::AutoExposureConfig* e,
                      const std::string& path) {
  ReadFields(r, n, path,
             {Num("target", &e->target), Num("tolerance", &e->tolerance), Num("min_ms", &e->min_ms),
              Num("max_ms", &e->max_ms)});
}

void ReadImager(YamlReader& r, const YAML::Node& n, sim::render::ImagerConfig* i,
                const std::string& path) {
  ReadFields(r, n, path,
             {Num("pixel_um", &i->pixel_um), Num("quantum_efficiency", &i->quantum_efficiency),
              Num("full_well_e", &i->full_well_e), Num("read_noise_e", &i->read_noise_e),
              Num("f_number", &i->f_number), Num("lens_transmission", &i->lens_transmission),
              Num("max_gain", &i->max_gain), Flag("noise", &i->noise)});
}

Field ExposureModeField(sim::render::ExposureMode* out) {
  return Pick("exposure_mode", out,
              {{"auto", sim::render::ExposureMode::kAuto},
               {"shutter_priority", sim::render::ExposureMode::kShutterPriority},
               {"manual", sim::render::ExposureMode::kManual}});
}

std::vector<Field> ColourCameraFields(sim::render::ColourCameraConfig* c) {
  return {Pick("imaging", &c->imaging,
               {{"physical", sim::render::Imaging::kPhysical},
                {"ideal", sim::render::Imaging::kIdeal}}),
          ExposureModeField(&c->exposure_mode),
          Num("exposure_ms", &c->exposure_ms),
          Num("gain", &c->gain),
          Num("psf_sigma_px", &c->psf_sigma_px),
          Flag("lens_distortion", &c->lens_distortion),
          Coefficients("distortion", &c->distortion),
          Flag("reports_distortion", &c->reports_distortion),
          Num("rgb_noise_std", &c->rgb_noise_std),
          Flag("bayer", &c->bayer),
          Num("rolling_shutter_ms", &c->rolling_shutter_ms)};
}

void ReadColourCameraSections(YamlReader& r, const YAML::Node& n, const std::string& path,
                              sim::render::ColourCameraConfig* c) {
  if (const YAML::Node a = n["auto_exposure"])
    ReadAutoExposure(r, a, &c->auto_exposure, path + ".auto_exposure");
  if (const YAML::Node m = n["imager"]) ReadImager(r, m, &c->imager, path + ".imager");
}

void ReadErrorModel(YamlReader& r, const YAML::Node& n, perception::DetectorErrorModelConfig* e) {
  ReadFields(r, n, "perception.detector.error_model",
             {Flag("enabled", &e->enabled),
              Num("bias_x0", &e->bias_x0),
              Num("bias_x1", &e->bias_x1),
              Num("bias_y0", &e->bias_y0),
              Num("bias_y1", &e->bias_y1),
              Num("bias_x", &e->bias_x),
              Num("bias_px", &e->bias_px),
              Num("blur_bias_x", &e->blur_bias_x),
              Num("score", &e->score),
              Num("score_per_blur_px", &e->score_per_blur_px),
              Num("score_noise", &e->score_noise),
              Num("score_drift", &e->score_drift),
              Num("score_drift_s", &e->score_drift_s),
              Num("noise_x", &e->noise_x),
              Num("noise_y", &e->noise_y),
              Num("noise_px", &e->noise_px),
              Num("miss", &e->miss),
              Num("miss_per_blur_px", &e->miss_per_blur_px),
              Num("miss_at_border", &e->miss_at_border),
              Num("false_positives", &e->false_positives),
              Num("false_positive_min_px", &e->false_positive_min_px),
              Num("false_positive_max_px", &e->false_positive_max_px),
              Num("false_positive_min_score", &e->false_positive_min_score),
              Num("false_positive_max_score", &e->false_positive_max_score)});
}

}  // namespace silbench::bench
