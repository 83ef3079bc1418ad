#pragma once
// `strider dataset stairs`, `strider train stairs`, `strider eval stairs`: the RGB-D stair
// classifier's data, training and evaluation (docs/perception.md, "RGB-D stairs").
#include <cstdio>

namespace strider::app {

int cmd_dataset(int argc, const char* const* argv, std::FILE* out, std::FILE* err);
int cmd_train(int argc, const char* const* argv, std::FILE* out, std::FILE* err);
int cmd_eval_stairs(int argc, const char* const* argv, std::FILE* out, std::FILE* err);

}  // namespace strider::app
