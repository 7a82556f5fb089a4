#include "nbv/evaluation/view_evaluator.hpp"

namespace nbv::evaluation {

void EvaluationConfig::validate(const std::string& where) const { config::validate(*this, where); }

EvaluationConfig loadEvaluationConfig(const YamlReader& r) { return config::load<EvaluationConfig>(r); }

}  // namespace nbv::evaluation
