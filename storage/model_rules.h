#pragma once
// What a stored model must be for recognition to read it safely: every
// index inside the model and every number finite. One rule for ImportModel,
// for a model a learning job is about to write, and for `sightline admin
// import` and `admin check`.

#include "sightline/v1/model.pb.h"
#include "storage/status.h"

namespace sightline::storage {

// INVALID_ARGUMENT naming the first offending field ("model.isms[2].parent:
// must name an earlier ISM (-1 for the root)"); the learning summary is
// informational and not checked.
Status CheckModelContent(const v1::SceneModel& model);

}  // namespace sightline::storage
