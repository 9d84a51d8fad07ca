// The `dataset:` section of a scene file (either bench): what `silbench dataset` renders, how it
// randomises the scene per sequence (domain randomisation) and which image augmentations of the
// trunk paper (§2.1.1) it applies. Plain aggregates with defaults; see docs/commands/dataset.md.
#pragma once

#include <string>
#include <vector>

#include "silbench/core/config_error.h"

namespace silbench::bench {

enum class LightMode { kSunny, kCloudy, kBacklit };
const char* LightModeName(LightMode mode);  // sunny, cloudy, backlit

// Which camera's images a dataset holds (the tube bench has only its RGB-D camera).
enum class DatasetCamera { kRgbd, kLeft, kRight };
const char* DatasetCameraName(DatasetCamera camera);  // rgbd, left, right

// What happens to an object below the visibility limits: dropped, or kept and flagged.
enum class LowVisibility { kDrop, kFlag };
const char* LowVisibilityName(LowVisibility policy);  // drop, flag

// random: each augmentation applies to an image with its probability (independently).
// expand: the paper's way; every render gives the original plus one image per enabled
// augmentation (5 images with all four).
enum class AugmentMode { kRandom, kExpand };
const char* AugmentModeName(AugmentMode mode);  // random, expand

// Domain randomisation, drawn once per sequence (tube bench: one simulated belt run; litchi
// bench: one rendered view of a settled cluster) from the sequence's seed.
struct LightRandomization {
  bool enabled = true;
  // Each sequence picks one: sunny (strong sun, low ambient), cloudy (weak sun, high ambient),
  // backlit (the sun shines from behind the targets towards the camera).
  std::vector<LightMode> modes{LightMode::kSunny, LightMode::kCloudy, LightMode::kBacklit};
  Range intensity{0.7, 1.3};  // multiplies the mode's sun and ambient
  Range warmth{-0.08, 0.08};  // colour temperature: + red, - blue
};
struct ColorRandomization {
  bool enabled = true;
  double target_jitter = 0.15;  // relative, per channel, per target (tube / fruit)
  bool background = true;       // random belt, floor, wall and backdrop colours
  Range background_value{0.12, 0.9};
};
struct TextureRandomization {
  bool enabled = true;
  // Seeded procedural textures (noise, stripes, blocks, speckle) on the targets, belt and boxes
  // (tube bench: 3 in 4 units each; litchi: fruits 1 in 2, backdrop 3 in 4), and the belt
  // texture's repeat scale.
  Range scale{0.5, 2.0};
};
struct SpeedRandomization {  // tube bench: belt speed, so motion blur varies
  bool enabled = true;
  Range speed{0.2, 0.8};  // m/s
};
struct TargetRandomization {  // tube bench: the tubes of a sequence
  bool enabled = true;
  Range diameter{0.03, 0.12};  // m
  Range spacing{0.25, 0.6};    // m between tube centres along the belt (plus the diameters)
  double lateral = 0.08;       // m, uniform +- offset across the belt
};
struct PoseRandomization {
  bool enabled = true;
  double position = 0.05;  // m, uniform +- per axis
  double look_at = 0.05;   // m, uniform +- per axis
};
struct CountRandomization {  // distractors / occluders: how many per sequence
  bool enabled = true;
  int min = 0, max = 3;
};
struct NoiseRandomization {
  bool enabled = true;
  Range rgb_std{0.0, 6.0};          // DN
  Range depth_subpixel{0.04, 0.2};  // px, the RMS model's matching error
  Range exposure_ms{2.0, 16.0};     // tube bench: exposure, so motion blur varies
};

struct DatasetRandomization {
  LightRandomization lighting;
  ColorRandomization colors;
  TextureRandomization textures;
  SpeedRandomization belt_speed;
  TargetRandomization targets;
  PoseRandomization camera_pose;
  CountRandomization distractors{true, 0, 4};  // unlabelled boxes beside and behind the targets
  CountRandomization occluders{true, 0, 2};    // posts (tube) / leaves (litchi) in front of them
  NoiseRandomization sensor_noise;
};

// Image augmentations (applied to the rendered image; labels follow).
struct BlurAugmentation {
  bool enabled = true;
  double probability = 0.2;
  Range length_px{5.0, 21.0};    // line kernel length
  Range angle_deg{-10.0, 10.0};  // from the image x axis (the belt's direction)
};
struct CopyCutAugmentation {
  bool enabled = true;
  double probability = 0.2;
  int count = 2;            // grey rectangles per image (paper: two)
  Range size{0.08, 0.25};   // side lengths as fractions of the image width / height
  Range grey{96.0, 160.0};  // DN
};
struct BrightnessAugmentation {
  bool enabled = true;
  double probability = 0.2;
  Range factor{0.6, 1.4};  // paper Fig. 9d: 0.7
};
struct SharpenAugmentation {
  bool enabled = true;
  double probability = 0.2;
  Range strength{0.5, 1.5};  // kernel centre 1 + 4 s, 4-neighbours -s
};
struct DatasetAugmentation {
  AugmentMode mode = AugmentMode::kRandom;
  BlurAugmentation motion_blur;
  CopyCutAugmentation copy_cut;
  BrightnessAugmentation brightness;
  SharpenAugmentation sharpen;
};

struct DatasetConfig {
  DatasetCamera camera = DatasetCamera::kRgbd;  // tube: rgbd; litchi: also the stereo rig's
  std::string class_name = "tube";              // tube bench: the label's class name (e.g. trunk)
  bool stem_class = false;  // litchi: also label the main stem and stalks as "stem"
  // litchi: fruits as two classes by maturity, ripe_fruit (0) and half_mature_fruit (1), then
  // cluster and stem (the classes of fruit-track's learned detector); false: one fruit class.
  bool maturity_classes = false;
  int frames_per_sequence = 16;  // tube: dataset frames per simulated run (one MOT sequence)
  int frame_stride = 3;          // tube: camera frames from one dataset frame to the next
  int views_per_cluster = 2;     // litchi: views rendered of each settled cluster
  // Objects whose visible part (visible pixels / full projected silhouette, the part outside
  // the image counting as hidden) is below this are dropped, or kept and flagged.
  double min_visible_fraction = 0.1;
  int min_visible_pixels = 16;
  LowVisibility low_visibility = LowVisibility::kDrop;
  DatasetRandomization randomize;
  DatasetAugmentation augment;

  void Validate() const;  // ConfigError naming the first invalid key (relative to dataset:)
};

}  // namespace silbench::bench
