#pragma once
#include <string>

#include "pinocchio/multibody.hpp"

// The model whose text archive (pinocchio.Model.saveToString()) is ``text``.
pinocchio::Model model_from_text(const std::string& text);
