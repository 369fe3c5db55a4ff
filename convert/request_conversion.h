#pragma once
// Requests that ask core/ for work, as the core options that do it. Fields a
// request leaves unset (zero, UNSPECIFIED) keep the core defaults, so every
// default is stated once, in core/. Inputs are assumed validated.

#include "core/learner.h"
#include "core/scene_model.h"
#include "core/symmetry.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/types.pb.h"

namespace sightline::convert {

// The request's strategy, optimizer, budgets, weights, relations and
// parameters; the request's object types merged over `symmetries` (the
// server's object database); `threads` evaluate one topology selection.
core::LearnOptions ToLearnOptions(const v1::LearnRequest& request, core::SymmetryTable symmetries,
                                  int threads);

// A model's recognition tolerances with a request's overrides: a bin size or
// angle <= 0 and an unset detector-noise field keep the model's (0 noise is a
// declaration: an exact detector).
core::RecognitionParameters WithOverrides(core::RecognitionParameters parameters,
                                          const v1::RecognitionParameters& overrides);

}  // namespace sightline::convert
