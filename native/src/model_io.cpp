// The model of the Python side, read from its text archive (pinocchio.Model.saveToString()).
// Its own translation unit: Pinocchio's serialization headers are the slowest part of the
// build, and a change to the step (step_core.cpp) need not compile them again.
#include "model_io.hpp"

#include "pinocchio/serialization.hpp"

pinocchio::Model model_from_text(const std::string& text) {
  pinocchio::Model model;
  model.loadFromString(text);
  return model;
}
