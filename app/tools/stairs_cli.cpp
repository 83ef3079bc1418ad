#include "stairs_cli.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "stair_dataset.hpp"
#include "stair_margin.hpp"
#include "strider/app/config.hpp"
#include "strider/perception/stair_classifier.hpp"
#include "strider/perception/stair_vision.hpp"

namespace strider::app {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

constexpr const char* kDatasetUsage =
    "usage: strider dataset stairs --world WORLD.yaml [--world ...] --out DIR [--frames N]\n"
    "                              [--seed S] [--robot ROBOT.yaml]\n"
    "  Renders N labelled RGB-D frames (default 400; a quarter each of human-eye stair,\n"
    "  human-eye non-stair, robot-eye stair, robot-eye non-stair) from the worlds into DIR:\n"
    "  NNNN_color.png, NNNN_depth.png (uint16 mm), labels.csv, camera.yaml. The camera is the\n"
    "  robot file's rgbd (default config/robot/p3at_sim.yaml).\n";
constexpr const char* kTrainUsage =
    "usage: strider train stairs --data DIR [--data ...] --out MODEL.yml\n"
    "                            [--variant geometric|thesis] [--rule "
    "both|positive|negative|margin]\n"
    "                            [--margin M] [--params PARAMS.yaml] [--seed S]\n"
    "                            [--validation DIR [--validation ...]]\n"
    "  Runs the stair pipeline on every frame and trains the classifier (deterministic).\n"
    "  --validation chooses the margin on those datasets (geometric, or --rule margin): the\n"
    "  one whose worst viewpoint is farthest above the targets (sensitivity 0.98,\n"
    "  specificity 0.93), and prints every candidate's figures.\n";
constexpr const char* kEvalUsage =
    "usage: strider eval stairs --data DIR --model MODEL.yml [--rule R] [--margin M]\n"
    "                           [--errors FILE.csv]\n"
    "  Runs the pipeline with the parameters the model was trained with and prints\n"
    "  stairs-vision sensitivity=... specificity=... frames=... fps=..., then one line\n"
    "  per viewpoint; --errors lists the misclassified frames.\n";

int usage(std::FILE* err, const char* cmd, const std::string& what, const char* text) {
  std::fprintf(err, "strider %s: %s\n%s", cmd, what.c_str(), text);
  return 2;
}

bool is_help(std::string_view a) {
  return a == "--help" || a == "-h";
}

bool parse_u64(const char* s, std::uint64_t& out) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (end == s || *end != '\0' || errno != 0 || s[0] == '-') return false;
  out = v;
  return true;
}

// The pipeline parameters: the params file's perception.stair_vision, or the defaults.
bool vision_params(const std::string& params_file, StairVisionConfig& out, std::FILE* err,
                   const char* cmd) {
  out = StairVisionConfig{};
  if (params_file.empty()) return true;
  try {
    out = load_params(params_file).stair_vision;
  } catch (const ConfigError& e) {
    std::fprintf(err, "strider %s: %s\n", cmd, e.what());
    return false;
  }
  return true;
}

// Runs the pipeline over a dataset, frame by frame; fn(label, vision) after each frame.
// seconds: the pipeline's and fn's time, image loading left out.
template <class Fn>
bool run_dataset(const StairDataset& d, const perception::StairVisionParams& p, std::FILE* err,
                 const char* cmd, double* seconds, Fn&& fn) {
  core::Arena arena("stairs");
  perception::StairVision vision;
  if (!vision.init(arena, d.intrinsics, p)) {
    std::fprintf(err, "strider %s: %s: the pipeline parameters do not fit these images\n", cmd,
                 d.dir.c_str());
    return false;
  }
  std::vector<std::uint8_t> bgr;
  std::vector<std::uint16_t> depth;
  double total = 0.0;
  for (const StairFrameLabel& l : d.labels) {
    std::string error;
    if (!load_stair_frame(d, l.frame, bgr, depth, &error)) {
      std::fprintf(err, "strider %s: %s\n", cmd, error.c_str());
      return false;
    }
    hal::RgbdFrame frame;
    frame.color = bgr;
    frame.depth = depth;
    const auto t0 = std::chrono::steady_clock::now();
    vision.process(frame, {l.pitch_deg * kDeg, l.roll_deg * kDeg, l.height_m});
    fn(l, vision);  // the classifier's time counts: it runs on the robot too
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (seconds != nullptr) *seconds = total;
  return true;
}

}  // namespace

int cmd_dataset(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  if (argc < 1 || std::string_view(argv[0]) != "stairs") {
    if (argc >= 1 && is_help(argv[0])) {
      std::fputs(kDatasetUsage, out);
      return 0;
    }
    return usage(err, "dataset", "expected the dataset kind: stairs", kDatasetUsage);
  }
  DatasetOptions opt;
  std::string robot_file = "config/robot/p3at_sim.yaml";
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (is_help(a)) {
      std::fputs(kDatasetUsage, out);
      return 0;
    }
    const bool has = i + 1 < argc;
    std::uint64_t v = 0;
    if (a == "--world" && has) {
      opt.worlds.emplace_back(argv[++i]);
    } else if (a == "--out" && has) {
      opt.out = argv[++i];
    } else if (a == "--robot" && has) {
      robot_file = argv[++i];
    } else if (a == "--frames" && has) {
      if (!parse_u64(argv[++i], v) || v < 4 || v > 100000) {
        return usage(err, "dataset", "--frames: expected a count in [4, 100000]", kDatasetUsage);
      }
      opt.frames = static_cast<std::uint32_t>(v);
    } else if (a == "--seed" && has) {
      if (!parse_u64(argv[++i], opt.seed)) {
        return usage(err, "dataset", "--seed: expected a non-negative integer", kDatasetUsage);
      }
    } else {
      return usage(err, "dataset", "unknown or incomplete option '" + std::string(a) + "'",
                   kDatasetUsage);
    }
  }
  if (opt.worlds.empty() || opt.out.empty()) {
    return usage(err, "dataset", "--world and --out are required", kDatasetUsage);
  }
  // The robot's camera intrinsics (its rgbd section).
  hal::CameraIntrinsics k;
  try {
    const RobotConfig rc = load_robot(robot_file);
    if (!rc.rgbd) {
      std::fprintf(err, "strider dataset: %s: expected a robot with an rgbd camera\n",
                   robot_file.c_str());
      return 2;
    }
    k = rc.rgbd->intrinsics();
  } catch (const ConfigError& e) {
    std::fprintf(err, "strider dataset: %s\n", e.what());
    return 2;
  }
  std::string error;
  if (!write_stair_dataset(opt, k, &error, err)) {
    std::fprintf(err, "strider dataset: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(out, "dataset stairs frames=%u out=%s\n", opt.frames, opt.out.c_str());
  return 0;
}

int cmd_train(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  if (argc < 1 || std::string_view(argv[0]) != "stairs") {
    if (argc >= 1 && is_help(argv[0])) {
      std::fputs(kTrainUsage, out);
      return 0;
    }
    return usage(err, "train", "expected the model kind: stairs", kTrainUsage);
  }
  std::vector<std::string> dirs, validation;
  std::string model, params_file;
  perception::StairTrainOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (is_help(a)) {
      std::fputs(kTrainUsage, out);
      return 0;
    }
    const bool has = i + 1 < argc;
    if (a == "--data" && has) {
      dirs.emplace_back(argv[++i]);
    } else if (a == "--validation" && has) {
      validation.emplace_back(argv[++i]);
    } else if (a == "--out" && has) {
      model = argv[++i];
    } else if (a == "--params" && has) {
      params_file = argv[++i];
    } else if (a == "--variant" && has) {
      if (!perception::parse_stair_variant(argv[++i], opt.variant)) {
        return usage(err, "train", "--variant: expected geometric or thesis", kTrainUsage);
      }
    } else if (a == "--rule" && has) {
      if (!perception::parse_stair_rule(argv[++i], opt.rule)) {
        return usage(err, "train", "--rule: expected both, positive, negative or margin",
                     kTrainUsage);
      }
    } else if (a == "--margin" && has) {
      opt.margin = std::strtod(argv[++i], nullptr);
    } else if (a == "--seed" && has) {
      if (!parse_u64(argv[++i], opt.seed)) {
        return usage(err, "train", "--seed: expected a non-negative integer", kTrainUsage);
      }
    } else {
      return usage(err, "train", "unknown or incomplete option '" + std::string(a) + "'",
                   kTrainUsage);
    }
  }
  if (dirs.empty() || model.empty()) {
    return usage(err, "train", "--data and --out are required", kTrainUsage);
  }
  if (!validation.empty() && opt.variant == perception::StairVariant::kThesis &&
      opt.rule != perception::StairRule::kMargin) {
    return usage(err, "train",
                 "--validation chooses a margin: the geometric variant or --rule margin",
                 kTrainUsage);
  }
  StairVisionConfig cfg;
  if (!vision_params(params_file, cfg, err, "train")) return 2;
  cfg.vision.features = opt.variant == perception::StairVariant::kThesis
                            ? perception::StairFeatures::kThesisDepth
                            : perception::StairFeatures::kGeometric;
  opt.pipeline = cfg.vision;
  const std::size_t dim = opt.variant == perception::StairVariant::kThesis
                              ? perception::kThesisDim
                              : perception::kStairFeatureDim;
  std::vector<float> x;
  std::vector<int> y;
  std::size_t frames = 0, ignored = 0;
  for (const std::string& dir : dirs) {
    StairDataset d;
    std::string error;
    if (!read_stair_dataset(dir, d, &error)) {
      std::fprintf(err, "strider train: %s\n", error.c_str());
      return 2;
    }
    const bool ok =
        run_dataset(d, cfg.vision, err, "train", nullptr,
                    [&](const StairFrameLabel& l, const perception::StairVision& v) {
                      ++frames;
                      // A group is a stair example when its edges lie on the flight (the stair's
                      // pixel box, 8 px of slack), a non-stair one when none do; in between it
                      // teaches nothing.
                      for (std::size_t g = 0; g < v.group_count(); ++g) {
                        const perception::LineGroup& grp = v.groups()[g];
                        std::uint32_t inside = 0;
                        for (std::uint32_t q = 0; q < grp.count; ++q) {
                          const perception::ImageLine& line = v.group_lines()[grp.first + q];
                          inside += l.stair && line.mx >= l.x0 - 8 && line.mx <= l.x1 + 8 &&
                                    line.my >= l.y0 - 8 && line.my <= l.y1 + 8;
                        }
                        int label = -1;
                        if (inside == grp.count) label = 1;
                        if (inside == 0) label = 0;
                        if (label < 0) {
                          ++ignored;
                          continue;
                        }
                        const perception::FeatureVector& f = v.feature(g);
                        x.insert(x.end(), f.v, f.v + dim);
                        y.push_back(label);
                      }
                    });
    if (!ok) return 1;
  }
  std::size_t positives = 0;
  for (const int v : y) positives += v == 1 ? 1 : 0;
  std::string error;
  perception::TrainedStairModel trained;
  if (!trained.train(x.data(), y.data(), y.size(), dim, opt, &error) ||
      !trained.write(model, opt.rule, opt.margin, &error)) {
    std::fprintf(err, "strider train: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(
      out, "train stairs variant=%s frames=%zu groups=%zu stair_groups=%zu ignored=%zu out=%s\n",
      perception::to_string(opt.variant), frames, y.size(), positives, ignored, model.c_str());
  if (validation.empty()) return 0;

  // The operating point: the trained model's decision values on the validation frames, the
  // margin chosen on them, and the same model written again with it.
  core::Arena arena("model");
  perception::StairClassifier clf;
  if (!clf.load(arena, model, &error)) {
    std::fprintf(err, "strider train: %s\n", error.c_str());
    return 1;
  }
  std::vector<StairFrameScore> scores;
  for (const std::string& dir : validation) {
    StairDataset d;
    if (!read_stair_dataset(dir, d, &error)) {
      std::fprintf(err, "strider train: %s\n", error.c_str());
      return 2;
    }
    const bool ok = run_dataset(d, clf.pipeline(), err, "train", nullptr,
                                [&](const StairFrameLabel& l, const perception::StairVision& v) {
                                  double best = -std::numeric_limits<double>::infinity();
                                  for (std::size_t g = 0; g < v.group_count(); ++g) {
                                    double s = 0.0;
                                    (void)clf.is_stair(v.feature(g), &s);
                                    best = std::max(best, s);
                                  }
                                  scores.push_back({l.stair, l.view, best});
                                });
    if (!ok) return 1;
  }
  const StairMarginChoice choice = choose_stair_margin(scores);
  if (choice.rows.empty()) return 1;
  for (std::size_t k = 0; k < choice.rows.size(); ++k) {
    const StairMarginRow& r = choice.rows[k];
    std::fprintf(out,
                 "validation margin=%.2f human sensitivity=%.4f specificity=%.4f robot "
                 "sensitivity=%.4f specificity=%.4f worst=%+.4f%s\n",
                 r.margin, r.view[0].sensitivity(), r.view[0].specificity(),
                 r.view[1].sensitivity(), r.view[1].specificity(), r.worst,
                 k == choice.chosen ? " chosen" : "");
  }
  if (!trained.write(model, opt.rule, choice.margin, &error)) {
    std::fprintf(err, "strider train: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(out, "train stairs margin=%.2f chosen on %zu validation frames out=%s\n",
               choice.margin, scores.size(), model.c_str());
  return 0;
}

int cmd_eval_stairs(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  std::string dir, model, errors_file;
  bool rule_set = false, margin_set = false;  // what is not given stays the model's
  perception::StairRule rule = perception::StairRule::kBoth;
  double margin = 0.0;
  for (int i = 0; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (is_help(a)) {
      std::fputs(kEvalUsage, out);
      return 0;
    }
    const bool has = i + 1 < argc;
    if (a == "--data" && has) {
      dir = argv[++i];
    } else if (a == "--model" && has) {
      model = argv[++i];
    } else if (a == "--rule" && has) {
      if (!perception::parse_stair_rule(argv[++i], rule)) {
        return usage(err, "eval stairs", "--rule: expected both, positive, negative or margin",
                     kEvalUsage);
      }
      rule_set = true;
    } else if (a == "--margin" && has) {
      margin = std::strtod(argv[++i], nullptr);
      margin_set = true;
    } else if (a == "--errors" && has) {
      errors_file = argv[++i];
    } else {
      return usage(err, "eval stairs", "unknown or incomplete option '" + std::string(a) + "'",
                   kEvalUsage);
    }
  }
  if (dir.empty() || model.empty()) {
    return usage(err, "eval stairs", "--data and --model are required", kEvalUsage);
  }
  core::Arena arena("model");
  perception::StairClassifier clf;
  std::string error;
  if (!clf.load(arena, model, &error)) {
    std::fprintf(err, "strider eval stairs: %s\n", error.c_str());
    return 2;
  }
  if (rule_set || margin_set) {
    clf.set_rule(rule_set ? rule : clf.rule(), margin_set ? margin : clf.margin());
  }
  StairDataset d;
  if (!read_stair_dataset(dir, d, &error)) {
    std::fprintf(err, "strider eval stairs: %s\n", error.c_str());
    return 2;
  }
  StairConfusion all, per_view[2];
  std::FILE* errors = errors_file.empty() ? nullptr : std::fopen(errors_file.c_str(), "w");
  if (!errors_file.empty() && errors == nullptr) {
    std::fprintf(err, "strider eval stairs: %s: cannot write\n", errors_file.c_str());
    return 2;
  }
  if (errors != nullptr) std::fputs("frame,error,view,groups\n", errors);
  std::size_t no_group[2] = {0, 0};  // stair frames where no group of lines formed
  double seconds = 0.0;
  const bool ok =
      run_dataset(d, clf.pipeline(), err, "eval stairs", &seconds,
                  [&](const StairFrameLabel& l, const perception::StairVision& v) {
                    bool stair = false;
                    for (std::size_t g = 0; g < v.group_count() && !stair; ++g)
                      stair = clf.is_stair(v.feature(g));
                    if (l.stair && v.group_count() == 0) ++no_group[static_cast<int>(l.view)];
                    if (stair != l.stair && errors != nullptr) {
                      std::fprintf(errors, "%u,%s,%s,%zu\n", l.frame, l.stair ? "missed" : "false",
                                   to_string(l.view), v.group_count());
                    }
                    all.add(l.stair, stair);
                    per_view[static_cast<int>(l.view)].add(l.stair, stair);
                  });
  if (errors != nullptr) std::fclose(errors);
  if (!ok) return 1;
  std::fprintf(out, "stairs-vision sensitivity=%.4f specificity=%.4f frames=%zu fps=%.1f\n",
               all.sensitivity(), all.specificity(), all.frames(),
               seconds > 0 ? static_cast<double>(all.frames()) / seconds : 0.0);
  for (int view = 0; view < 2; ++view) {
    const StairConfusion& c = per_view[view];
    std::fprintf(out,
                 "stairs-vision view=%s sensitivity=%.4f specificity=%.4f frames=%zu tp=%zu "
                 "fn=%zu tn=%zu fp=%zu fn_no_group=%zu\n",
                 to_string(static_cast<StairView>(view)), c.sensitivity(), c.specificity(),
                 c.frames(), c.tp, c.fn, c.tn, c.fp, no_group[view]);
  }
  std::fprintf(out, "stairs-vision variant=%s rule=%s margin=%g model=%s\n",
               perception::to_string(clf.variant()), perception::to_string(clf.rule()),
               clf.margin(), model.c_str());
  return 0;
}

}  // namespace strider::app
