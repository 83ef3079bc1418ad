#include "strider/perception/stair_classifier.hpp"

#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

namespace strider::perception {

namespace {

constexpr int kModelVersion = 1;

// OpenCV's sign for a two-class SVM or a one-class one is an implementation detail; the
// trainer measures it on the training data against predict() and stores it with the model.
double measured_sign(const cv::Ptr<cv::ml::SVM>& svm, const cv::Mat& x, const SvmFunction& f) {
  int agree = 0, disagree = 0;
  for (int i = 0; i < x.rows; ++i) {
    const double v = f.value(x.ptr<float>(i));
    if (std::fabs(v) < 1e-6) continue;
    // One-class: predict is 1 for an inlier. Two-class (labels 0 / 1): 1 is a stair.
    const bool positive = svm->predict(x.row(i)) > 0.5F;
    ((v > 0) == positive ? agree : disagree)++;
  }
  return agree >= disagree ? 1.0 : -1.0;
}

bool extract(const cv::Ptr<cv::ml::SVM>& svm, SvmFunction& f, cv::Mat& sv, cv::Mat& alpha) {
  sv = svm->getSupportVectors();
  cv::Mat idx;
  f.rho = svm->getDecisionFunction(0, alpha, idx);
  if (sv.type() != CV_32F || alpha.type() != CV_64F) return false;
  // Compressed linear models carry one vector; RBF models index into the support vectors.
  cv::Mat ordered(idx.rows * idx.cols, sv.cols, CV_32F);
  for (int i = 0; i < ordered.rows; ++i) sv.row(idx.at<int>(i)).copyTo(ordered.row(i));
  sv = ordered;
  f.dim = static_cast<std::uint32_t>(sv.cols);
  f.count = static_cast<std::uint32_t>(sv.rows);
  f.rbf = svm->getKernelType() == cv::ml::SVM::RBF;
  f.gamma = svm->getGamma();
  f.sv = sv.ptr<float>();
  f.alpha = alpha.ptr<double>();
  return f.rbf || svm->getKernelType() == cv::ml::SVM::LINEAR;
}

cv::Ptr<cv::ml::SVM> read_svm(const cv::FileNode& node) {
  if (node.empty()) return {};
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->read(node);
  if (!svm->isTrained()) return {};
  return svm;
}

}  // namespace

const char* to_string(StairVariant v) {
  return v == StairVariant::kThesis ? "thesis" : "geometric";
}

const char* to_string(StairRule r) {
  switch (r) {
    case StairRule::kBoth:
      return "both";
    case StairRule::kPositive:
      return "positive";
    case StairRule::kNegative:
      return "negative";
    case StairRule::kMargin:
      return "margin";
  }
  return "both";
}

const char* to_string(StairFeatures f) {
  return f == StairFeatures::kThesisDepth ? "thesis-depth" : "geometric";
}

bool parse_stair_variant(const std::string& s, StairVariant& out) {
  if (s == "thesis")
    out = StairVariant::kThesis;
  else if (s == "geometric")
    out = StairVariant::kGeometric;
  else
    return false;
  return true;
}

bool parse_stair_rule(const std::string& s, StairRule& out) {
  if (s == "both")
    out = StairRule::kBoth;
  else if (s == "positive")
    out = StairRule::kPositive;
  else if (s == "negative")
    out = StairRule::kNegative;
  else if (s == "margin")
    out = StairRule::kMargin;
  else
    return false;
  return true;
}

double SvmFunction::value(const float* x) const {
  double sum = -rho;
  for (std::uint32_t i = 0; i < count; ++i) {
    const float* s = sv + static_cast<std::size_t>(i) * dim;
    double k = 0.0;
    if (rbf) {
      for (std::uint32_t d = 0; d < dim; ++d) {
        const double e = static_cast<double>(x[d]) - s[d];
        k += e * e;
      }
      k = std::exp(-gamma * k);
    } else {
      for (std::uint32_t d = 0; d < dim; ++d) k += static_cast<double>(x[d]) * s[d];
    }
    sum += alpha[i] * k;
  }
  return sign * sum;
}

bool decide(StairVariant v, StairRule rule, double margin, double positive, double negative) {
  if (v == StairVariant::kGeometric) return positive > margin;
  switch (rule) {
    case StairRule::kBoth:
      return positive > 0.0 && negative <= 0.0;
    case StairRule::kPositive:
      return positive > 0.0;
    case StairRule::kNegative:
      return negative <= 0.0;
    case StairRule::kMargin:
      return positive - negative > margin;
  }
  return false;
}

bool StairClassifier::is_stair(const FeatureVector& f, double* score) const {
  const double p = pos_.value(f.v);
  const double n = variant_ == StairVariant::kThesis ? neg_.value(f.v) : 0.0;
  if (score != nullptr) *score = p - n;
  return decide(variant_, rule_, margin_, p, n);
}

bool StairClassifier::load(core::Arena& arena, const std::string& path, std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = path + ": " + what;
    return false;
  };
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) return fail("cannot open the model file");
  } catch (const cv::Exception& e) {
    return fail(std::string("not a model file (") + e.what() + ")");
  }
  if (static_cast<int>(fs["strider_stairs_model"]) != kModelVersion) {
    return fail("strider_stairs_model: expected 1 (a Strider stair model)");
  }
  const std::string variant = static_cast<std::string>(fs["variant"]);
  if (!parse_stair_variant(variant, variant_)) {
    return fail("variant: expected thesis or geometric, got '" + variant + "'");
  }
  const std::string rule = static_cast<std::string>(fs["rule"]);
  if (!parse_stair_rule(rule, rule_)) {
    return fail("rule: expected both, positive, negative or margin, got '" + rule + "'");
  }
  margin_ = static_cast<double>(fs["margin"]);
  max_range_ = static_cast<float>(static_cast<double>(fs["max_range_m"]));
  const cv::FileNode pl = fs["pipeline"];
  if (pl.empty() || !pl.isMap() || pl["dilate_kernel"].size() != 2 || pl["canny"].size() != 2) {
    return fail("pipeline: expected the pipeline parameters the model was trained with");
  }
  StairVisionParams& pp = pipeline_;
  pp = StairVisionParams{};
  pp.dilate_width = static_cast<std::uint32_t>(static_cast<int>(pl["dilate_kernel"][0]));
  pp.dilate_height = static_cast<std::uint32_t>(static_cast<int>(pl["dilate_kernel"][1]));
  pp.canny_low = static_cast<std::uint32_t>(static_cast<int>(pl["canny"][0]));
  pp.canny_high = static_cast<std::uint32_t>(static_cast<int>(pl["canny"][1]));
  pp.hough_rho = static_cast<double>(pl["hough_rho"]);
  pp.hough_theta_deg = static_cast<double>(pl["hough_theta_deg"]);
  pp.hough_threshold = static_cast<std::uint32_t>(static_cast<int>(pl["hough_threshold"]));
  pp.min_line_length = static_cast<std::uint32_t>(static_cast<int>(pl["hough_min_length"]));
  pp.max_line_gap = static_cast<std::uint32_t>(static_cast<int>(pl["hough_max_gap"]));
  pp.max_lines = static_cast<std::uint32_t>(static_cast<int>(pl["hough_max_lines"]));
  pp.hough_track_edges = static_cast<int>(pl["hough_track_edges"]) != 0;
  pp.max_line_angle_deg = static_cast<double>(pl["max_line_angle_deg"]);
  pp.duplicate_px = static_cast<double>(pl["duplicate_px"]);
  pp.group_slope_deg = static_cast<double>(pl["group_slope_deg"]);
  pp.group_window_px = static_cast<double>(pl["group_window_px"]);
  pp.min_group_lines = static_cast<std::uint32_t>(static_cast<int>(pl["min_group_lines"]));
  pp.max_range_m = max_range_;
  // Absent in models from before depth edges: those were trained without them.
  pp.edge_depth_px = static_cast<std::uint32_t>(static_cast<int>(pl["edge_depth_px"]));
  pp.group_depth_gap_m = static_cast<double>(pl["group_depth_gap_m"]);
  pp.depth_edges = static_cast<int>(pl["depth_edges"]) != 0;
  if (pp.depth_edges) {
    pp.depth_smooth_px = static_cast<std::uint32_t>(static_cast<int>(pl["depth_smooth_px"]));
    pp.depth_jump_m = static_cast<double>(pl["depth_jump_m"]);
    pp.depth_jump_per_m2 = static_cast<double>(pl["depth_jump_per_m2"]);
    pp.depth_merge_px = static_cast<double>(pl["depth_merge_px"]);
  }
  features_ =
      variant_ == StairVariant::kThesis ? StairFeatures::kThesisDepth : StairFeatures::kGeometric;
  pp.features = features_;
  const std::size_t dim = variant_ == StairVariant::kThesis ? kThesisDim : kStairFeatureDim;
  cv::Ptr<cv::ml::SVM> svm[2];
  const char* names[2] = {variant_ == StairVariant::kThesis ? "positive" : "binary", "negative"};
  const int models = variant_ == StairVariant::kThesis ? 2 : 1;
  cv::Mat sv[2], alpha[2];
  double signs[2] = {static_cast<double>(fs["positive_sign"]),
                     static_cast<double>(fs["negative_sign"])};
  std::size_t total = 0;
  for (int m = 0; m < models; ++m) {
    try {
      svm[m] = read_svm(fs[names[m]]);
    } catch (const cv::Exception& e) {
      return fail(std::string(names[m]) + ": not an OpenCV SVM (" + e.what() + ")");
    }
    SvmFunction& f = m == 0 ? pos_ : neg_;
    if (!svm[m] || !extract(svm[m], f, sv[m], alpha[m])) {
      return fail(std::string(names[m]) + ": expected a trained linear or RBF OpenCV SVM");
    }
    if (f.dim != dim) {
      return fail(std::string(names[m]) + ": expected " + std::to_string(dim) +
                  "-dimensional vectors, the SVM has " + std::to_string(f.dim));
    }
    if (signs[m] != 1.0 && signs[m] != -1.0) {
      return fail(std::string(m == 0 ? "positive_sign" : "negative_sign") + ": expected 1 or -1");
    }
    f.sign = signs[m];
    total += f.count;
  }
  if (!sv_.init(arena, total * dim) || !alpha_.init(arena, total)) {
    return fail("arena too small for the support vectors");
  }
  for (int m = 0; m < models; ++m) {
    SvmFunction& f = m == 0 ? pos_ : neg_;
    const std::size_t first = alpha_.size();
    for (std::uint32_t i = 0; i < f.count; ++i) {
      (void)alpha_.push_back(f.alpha[i]);
      for (std::size_t d = 0; d < dim; ++d) (void)sv_.push_back(f.sv[i * dim + d]);
    }
    f.alpha = alpha_.data() + first;
    f.sv = sv_.data() + first * dim;
  }
  if (models == 1) neg_ = SvmFunction{};
  return true;
}

const char* pipeline_difference(const StairVisionParams& a, const StairVisionParams& b,
                                std::string* what) {
  auto differs = [&](double x, double y) {
    if (std::fabs(x - y) <= 1e-9 * std::max(1.0, std::fabs(x))) return false;
    if (what != nullptr) *what = std::to_string(x) + " vs " + std::to_string(y);
    return true;
  };
  if (differs(a.dilate_width, b.dilate_width) || differs(a.dilate_height, b.dilate_height)) {
    return "dilate_kernel";
  }
  if (differs(a.canny_low, b.canny_low) || differs(a.canny_high, b.canny_high)) {
    return "canny";
  }
  if (differs(a.hough_rho, b.hough_rho)) return "hough.rho";
  if (differs(a.hough_theta_deg, b.hough_theta_deg)) return "hough.theta_deg";
  if (differs(a.hough_threshold, b.hough_threshold)) return "hough.threshold";
  if (differs(a.min_line_length, b.min_line_length)) return "hough.min_length";
  if (differs(a.max_line_gap, b.max_line_gap)) return "hough.max_gap";
  if (differs(a.hough_track_edges ? 1 : 0, b.hough_track_edges ? 1 : 0)) {
    return "hough.track_edges";
  }
  if (differs(a.max_line_angle_deg, b.max_line_angle_deg)) return "max_line_angle_deg";
  if (differs(a.duplicate_px, b.duplicate_px)) return "duplicate_px";
  if (differs(a.group_slope_deg, b.group_slope_deg)) return "group_slope_deg";
  if (differs(a.group_window_px, b.group_window_px)) return "group_window_px";
  if (differs(a.min_group_lines, b.min_group_lines)) return "min_group_lines";
  if (differs(a.max_range_m, b.max_range_m)) return "max_range";
  if (differs(a.edge_depth_px, b.edge_depth_px)) return "edge_depth_px";
  if (differs(a.group_depth_gap_m, b.group_depth_gap_m)) return "group_depth_gap";
  if (differs(a.depth_edges ? 1 : 0, b.depth_edges ? 1 : 0)) return "depth_edges.enabled";
  if (a.depth_edges) {
    if (differs(a.depth_smooth_px, b.depth_smooth_px)) return "depth_edges.smooth_px";
    if (differs(a.depth_jump_m, b.depth_jump_m)) return "depth_edges.jump";
    if (differs(a.depth_jump_per_m2, b.depth_jump_per_m2)) return "depth_edges.jump_per_m2";
    if (differs(a.depth_merge_px, b.depth_merge_px)) return "depth_edges.merge_px";
  }
  return nullptr;
}

struct TrainedStairModel::Impl {
  StairTrainOptions opt;
  std::size_t vectors = 0, stairs = 0;
  cv::Ptr<cv::ml::SVM> svm[2];  // thesis: positive, negative; geometric: the binary one
  double signs[2] = {1.0, 1.0};
};

TrainedStairModel::TrainedStairModel() = default;
TrainedStairModel::~TrainedStairModel() = default;
TrainedStairModel::TrainedStairModel(TrainedStairModel&&) noexcept = default;
TrainedStairModel& TrainedStairModel::operator=(TrainedStairModel&&) noexcept = default;

bool TrainedStairModel::train(const float* x, const int* labels, std::size_t n, std::size_t dim,
                              const StairTrainOptions& opt, std::string* error) {
  impl_.reset();
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  const std::size_t want = opt.variant == StairVariant::kThesis ? kThesisDim : kStairFeatureDim;
  if (dim != want) return fail("feature dimension does not match the variant");
  const StairFeatures expected = opt.variant == StairVariant::kThesis ? StairFeatures::kThesisDepth
                                                                      : StairFeatures::kGeometric;
  if (opt.pipeline.features != expected) return fail("pipeline features do not match the variant");
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n; ++i) pos += labels[i] == 1 ? 1 : 0;
  if (pos < 2 || n - pos < 2)
    return fail("training needs at least two stair and two non-stair groups");
  auto m = std::make_unique<Impl>();
  m->opt = opt;
  m->vectors = n;
  m->stairs = pos;
  cv::setRNGSeed(static_cast<int>(opt.seed & 0x7fffffff));
  cv::setNumThreads(1);  // the same result on any machine
  const cv::Mat all(static_cast<int>(n), static_cast<int>(dim), CV_32F,
                    const_cast<float*>(x));  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  const auto term =
      cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 100000, 1e-6);
  if (opt.variant == StairVariant::kThesis) {
    for (int k = 0; k < 2; ++k) {
      const int want_label = k == 0 ? 1 : 0;
      cv::Mat part;
      for (std::size_t i = 0; i < n; ++i) {
        if (labels[i] == want_label) part.push_back(all.row(static_cast<int>(i)));
      }
      cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
      svm->setType(cv::ml::SVM::ONE_CLASS);
      svm->setKernel(cv::ml::SVM::RBF);
      svm->setNu(opt.nu);
      svm->setGamma(opt.gamma > 0.0 ? opt.gamma : 1.0 / static_cast<double>(dim));
      svm->setTermCriteria(term);
      cv::Mat ones(part.rows, 1, CV_32S, cv::Scalar(1));
      if (!svm->train(part, cv::ml::ROW_SAMPLE, ones)) return fail("one-class SVM training failed");
      SvmFunction f;
      cv::Mat sv, alpha;
      if (!extract(svm, f, sv, alpha)) return fail("unexpected SVM layout");
      m->signs[k] = measured_sign(svm, part, f);
      m->svm[k] = svm;
    }
    impl_ = std::move(m);
    return true;
  }
  cv::Mat y(static_cast<int>(n), 1, CV_32S);
  for (std::size_t i = 0; i < n; ++i) y.at<int>(static_cast<int>(i)) = labels[i] == 1 ? 1 : 0;
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::RBF);
  svm->setTermCriteria(term);
  cv::Ptr<cv::ml::TrainData> data = cv::ml::TrainData::create(all, cv::ml::ROW_SAMPLE, y);
  bool ok = false;
  if (opt.c > 0.0 && opt.gamma > 0.0) {
    svm->setC(opt.c);
    svm->setGamma(opt.gamma);
    ok = svm->train(data);
  } else {
    // 5-fold cross-validation over OpenCV's default C and gamma grids (shuffled with the
    // seeded RNG above, so the choice repeats).
    ok = svm->trainAuto(data, 5);
  }
  if (!ok) return fail("SVM training failed");
  SvmFunction f;
  cv::Mat sv, alpha;
  if (!extract(svm, f, sv, alpha)) return fail("unexpected SVM layout");
  m->signs[0] = measured_sign(svm, all, f);
  m->svm[0] = svm;
  impl_ = std::move(m);
  return true;
}

bool TrainedStairModel::write(const std::string& path, StairRule rule, double margin,
                              std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!impl_) return fail("no trained model to write");
  const StairTrainOptions& opt = impl_->opt;
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) return fail(path + ": cannot write the model file");
  fs << "strider_stairs_model" << kModelVersion;
  fs << "variant" << to_string(opt.variant);
  fs << "features"
     << to_string(opt.variant == StairVariant::kThesis ? StairFeatures::kThesisDepth
                                                       : StairFeatures::kGeometric);
  fs << "rule" << to_string(rule) << "margin" << margin;
  const StairVisionParams& pp = opt.pipeline;
  fs << "max_range_m" << static_cast<double>(pp.max_range_m);
  fs << "pipeline"
     << "{";
  fs << "dilate_kernel"
     << "[" << static_cast<int>(pp.dilate_width) << static_cast<int>(pp.dilate_height) << "]";
  fs << "canny"
     << "[" << static_cast<int>(pp.canny_low) << static_cast<int>(pp.canny_high) << "]";
  fs << "hough_rho" << pp.hough_rho << "hough_theta_deg" << pp.hough_theta_deg;
  fs << "hough_threshold" << static_cast<int>(pp.hough_threshold);
  fs << "hough_min_length" << static_cast<int>(pp.min_line_length);
  fs << "hough_max_gap" << static_cast<int>(pp.max_line_gap);
  fs << "hough_max_lines" << static_cast<int>(pp.max_lines);
  fs << "hough_track_edges" << static_cast<int>(pp.hough_track_edges);
  fs << "max_line_angle_deg" << pp.max_line_angle_deg << "duplicate_px" << pp.duplicate_px;
  fs << "group_slope_deg" << pp.group_slope_deg << "group_window_px" << pp.group_window_px;
  fs << "min_group_lines" << static_cast<int>(pp.min_group_lines);
  fs << "edge_depth_px" << static_cast<int>(pp.edge_depth_px);
  fs << "group_depth_gap_m" << pp.group_depth_gap_m;
  fs << "depth_edges" << static_cast<int>(pp.depth_edges);
  if (pp.depth_edges) {
    fs << "depth_smooth_px" << static_cast<int>(pp.depth_smooth_px);
    fs << "depth_jump_m" << pp.depth_jump_m << "depth_jump_per_m2" << pp.depth_jump_per_m2;
    fs << "depth_merge_px" << pp.depth_merge_px;
  }
  fs << "}";
  fs << "training_vectors" << static_cast<int>(impl_->vectors) << "training_stairs"
     << static_cast<int>(impl_->stairs);
  if (opt.variant == StairVariant::kThesis) {
    for (int k = 0; k < 2; ++k) {
      fs << (k == 0 ? "positive" : "negative") << "{";
      impl_->svm[k]->write(fs);
      fs << "}";
    }
    fs << "positive_sign" << impl_->signs[0] << "negative_sign" << impl_->signs[1];
    return true;
  }
  fs << "binary"
     << "{";
  impl_->svm[0]->write(fs);
  fs << "}";
  fs << "positive_sign" << impl_->signs[0] << "negative_sign" << 1.0;
  fs << "chosen_c" << impl_->svm[0]->getC() << "chosen_gamma" << impl_->svm[0]->getGamma();
  return true;
}

bool train_stair_classifier(const float* x, const int* labels, std::size_t n, std::size_t dim,
                            const StairTrainOptions& opt, const std::string& path,
                            std::string* error) {
  TrainedStairModel model;
  return model.train(x, labels, n, dim, opt, error) &&
         model.write(path, opt.rule, opt.margin, error);
}

}  // namespace strider::perception
