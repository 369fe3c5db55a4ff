#pragma once
// Human-readable output of the CLI: plain functions from response messages
// to text, so the wording is testable without a server. Every function
// returns whole lines ending in '\n' unless it says otherwise.

#include <string>
#include <vector>

#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/search.pb.h"

namespace sightline::cli {

// "demo-…  breakfast_setting  60 snapshots, 6 objects".
std::string FormatDemonstrationLine(const v1::Demonstration& demonstration);
// A table: id, category, snapshots, objects, created, source.
std::string FormatDemonstrationTable(const std::vector<v1::Demonstration>& demonstrations);
// Every field; the snapshots object by object when present.
std::string FormatDemonstration(const v1::Demonstration& demonstration);

std::string FormatJob(const v1::Job& job);
// The stage of topology selection's search, whose figures FormatProgress
// always shows.
inline constexpr const char* kSearchStage = "search";
// One line without '\n': stage, percent and the figures set, e.g.
// "learning    [#######-------------]  35%  iteration 12  best cost 0.4100";
// in the search stage the iteration, the best cost, and the best topology's
// false-positive rate and mean recognition time:
// "search      [##########----------]  52%  iteration 7  best cost 0.840  FP 6.0%  210 µs".
std::string FormatProgress(const v1::JobProgress& progress);
// The integer percent FormatProgress shows.
int ProgressPercent(const v1::JobProgress& progress);
std::string FormatLearnSummary(const v1::LearnSummary& summary);

// The declared fields, "0.020 m, 4.0°", without '\n'; "" when none is.
std::string FormatDetectorNoise(const v1::DetectorNoise& noise);

// A table: name, version, objects, ISMs, strategy, created.
std::string FormatModelTable(const std::vector<v1::SceneModel>& models);
// Metadata, objects with symmetry, topology pairs (in `--topology` PAIRS
// syntax), the ISM tree indented, and the learning summary.
std::string FormatModel(const v1::SceneModel& model);

// Position and yaw/pitch/roll (Z-Y-X, degrees), without '\n'.
std::string FormatPose(const v1::Pose& pose);
// Every instance with its matched and missing objects, sub-instances
// indented; "no scene recognized" when there is none.
std::string FormatRecognizeResponse(const v1::RecognizeResponse& response);

// "lab  version 2  500 x 500 cells of 0.0138 m (6.92 x 6.92 m), origin (-3.000, -3.000)".
std::string FormatEnvironmentLine(const v1::Environment& environment);
// A table: name, version, size, resolution, created.
std::string FormatEnvironmentTable(const std::vector<v1::Environment>& environments);

// The instances that predicted, then per predicted object: how many poses,
// their mean position and spread (RMS distance from the mean), and the
// source categories; "nothing to predict" when there is none.
std::string FormatPredictPosesResponse(const v1::PredictPosesResponse& response);

// The chosen view: robot state, camera pose, types to search, utility and
// every cost term; or why there is none.
std::string FormatNextBestViewResponse(const v1::NextBestViewResponse& response);

}  // namespace sightline::cli
