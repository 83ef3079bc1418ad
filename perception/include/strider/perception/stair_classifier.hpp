#pragma once
// The stair / non-stair decision on a group's feature vector.
//
// Two variants, both trained with OpenCV's ml module and stored in one YAML model file:
// - thesis: two one-class RBF SVMs on the thesis' depth vector, one trained on stair groups
//   (positive), one on non-stair groups (negative), combined by an explicit rule;
// - geometric: a two-class RBF C-SVM on the gravity-aligned rise / run vector.
// At run time the support vectors, weights and offsets are copied out of the OpenCV models
// into arena storage at init and the decision function is evaluated here, allocation-free.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "strider/core/arena.hpp"
#include "strider/core/fixed_vector.hpp"
#include "strider/perception/stair_vision.hpp"

namespace strider::perception {

enum class StairVariant : std::uint8_t { kThesis, kGeometric };

// How the thesis' two SVMs combine (an inlier is a positive decision value):
enum class StairRule : std::uint8_t {
  kBoth,      // stair: inlier of the positive SVM and outlier of the negative one
  kPositive,  // stair: inlier of the positive SVM
  kNegative,  // stair: outlier of the negative SVM
  kMargin,    // stair: positive value - negative value > margin
};

[[nodiscard]] const char* to_string(StairVariant v);
[[nodiscard]] const char* to_string(StairRule r);
[[nodiscard]] const char* to_string(StairFeatures f);
[[nodiscard]] bool parse_stair_variant(const std::string& s, StairVariant& out);
[[nodiscard]] bool parse_stair_rule(const std::string& s, StairRule& out);

// One SVM's decision function: sum_i alpha_i K(sv_i, x) - rho, K linear or RBF.
struct SvmFunction {
  std::uint32_t dim = 0, count = 0;
  bool rbf = true;
  double gamma = 1.0, rho = 0.0;
  double sign = 1.0;  // OpenCV's two-class value is positive for the first (lower) label
  const float* sv = nullptr;
  const double* alpha = nullptr;
  [[nodiscard]] double value(const float* x) const;
};

// The decision on both SVM values (thesis) or on the one value (geometric).
[[nodiscard]] bool decide(StairVariant v, StairRule rule, double margin, double positive,
                          double negative);

class StairClassifier {
 public:
  // Reads MODEL.yml; false with a message naming the file and what is wrong.
  [[nodiscard]] bool load(core::Arena& arena, const std::string& path, std::string* error);

  // Decision score of one vector (stair when is_stair); score: positive - negative for the
  // thesis variant, the SVM's stair value for the geometric one.
  [[nodiscard]] bool is_stair(const FeatureVector& f, double* score = nullptr) const;

  [[nodiscard]] StairVariant variant() const { return variant_; }
  [[nodiscard]] StairFeatures features() const { return features_; }
  [[nodiscard]] StairRule rule() const { return rule_; }
  [[nodiscard]] double margin() const { return margin_; }
  [[nodiscard]] float max_range_m() const { return max_range_; }
  void set_rule(StairRule r, double margin) {
    rule_ = r;
    margin_ = margin;
  }
  // The pipeline parameters the model was trained with (its features depend on them).
  [[nodiscard]] const StairVisionParams& pipeline() const { return pipeline_; }
  [[nodiscard]] const SvmFunction& positive() const { return pos_; }
  [[nodiscard]] const SvmFunction& negative() const { return neg_; }

 private:
  StairVariant variant_ = StairVariant::kGeometric;
  StairFeatures features_ = StairFeatures::kGeometric;
  StairRule rule_ = StairRule::kBoth;
  double margin_ = 0.0;
  float max_range_ = 10.0F;
  StairVisionParams pipeline_{};
  SvmFunction pos_, neg_;  // geometric: pos_ only
  core::FixedVector<float> sv_;
  core::FixedVector<double> alpha_;
};

struct StairTrainOptions {
  StairVariant variant = StairVariant::kGeometric;
  StairRule rule = StairRule::kBoth;
  double margin = 0.0;
  double nu = 0.05;    // one-class SVMs (thesis)
  double gamma = 0.0;  // 0: chosen by cross-validation (geometric) or 1 / dim (thesis)
  double c = 0.0;      // 0: chosen by cross-validation (geometric)
  std::uint64_t seed = 1;
  StairVisionParams pipeline{};  // recorded in the model
};

// The first pipeline parameter that differs between a and b (its config key under
// perception.stair_vision), or nullptr when they agree; `what` gets both values.
[[nodiscard]] const char* pipeline_difference(const StairVisionParams& a,
                                              const StairVisionParams& b, std::string* what);

// A trained model in memory (OpenCV's SVMs behind the pointer: they stay out of this header),
// written with any rule and margin, so choosing the operating point does not train again.
class TrainedStairModel {
 public:
  TrainedStairModel();
  ~TrainedStairModel();
  TrainedStairModel(TrainedStairModel&&) noexcept;
  TrainedStairModel& operator=(TrainedStairModel&&) noexcept;
  TrainedStairModel(const TrainedStairModel&) = delete;
  TrainedStairModel& operator=(const TrainedStairModel&) = delete;

  // From n vectors of the variant's dimension (row-major) with labels 1 (stair) / 0.
  // Deterministic for a given input and seed. false + message on error.
  [[nodiscard]] bool train(const float* x, const int* labels, std::size_t n, std::size_t dim,
                           const StairTrainOptions& opt, std::string* error);
  // The model file (MODEL.yml, StairClassifier::load reads it) with this rule and margin.
  [[nodiscard]] bool write(const std::string& path, StairRule rule, double margin,
                           std::string* error) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// train, then write with opt's rule and margin.
[[nodiscard]] bool train_stair_classifier(const float* x, const int* labels, std::size_t n,
                                          std::size_t dim, const StairTrainOptions& opt,
                                          const std::string& path, std::string* error);

}  // namespace strider::perception
