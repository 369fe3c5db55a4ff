#!/usr/bin/env bash
# Regenerates the binary seeds of tests/fuzz/corpus: the asr-ros recordings
# of fuzz_asr_recording (sqlite3 CLI) and the protobuf requests of
# fuzz_request_validation (protoc --encode, after the selector byte that
# fuzz_request_validation.cc maps to the request type). The JSON seeds of
# fuzz_demonstration_json are hand-written files. Needs sqlite3 and protoc.
# Usage: tests/fuzz/make_corpus.sh
set -euo pipefail
cd "$(dirname "$0")"
root=$(cd ../.. && pwd)

# --- fuzz_asr_recording: small pages keep each file a few KB.
asr=corpus/fuzz_asr_recording
rm -f "$asr"/*.sqlite
pose="px FLOAT, py FLOAT, pz FLOAT, qw FLOAT, qx FLOAT, qy FLOAT, qz FLOAT"
common="PRAGMA page_size = 512;
CREATE TABLE recorded_patterns (id INTEGER PRIMARY KEY, name TEXT UNIQUE);
CREATE TABLE recorded_sets (id INTEGER PRIMARY KEY, patternId INTEGER);
INSERT INTO recorded_patterns VALUES (1, 'breakfast'), (2, 'coffee');
INSERT INTO recorded_sets VALUES (1, 1), (2, 1), (3, 2), (4, 2);"
v1="$common
CREATE TABLE recorded_objects (id INTEGER PRIMARY KEY, type TEXT, observedId TEXT, setId INTEGER, $pose, ressourcePath TEXT);"
v2="$common
CREATE TABLE recorded_objects (id INTEGER PRIMARY KEY, type TEXT, observedId TEXT, resourcePath TEXT);
CREATE TABLE recorded_poses (id INTEGER PRIMARY KEY, objectId INTEGER, setId INTEGER, $pose);
INSERT INTO recorded_objects VALUES (1, 'Cup', '1', ''), (2, 'Plate', '1', ''), (3, 'Mug', '7', '');"
v1_rows="INSERT INTO recorded_objects (type, observedId, setId, px, py, pz, qw, qx, qy, qz) VALUES
  ('Cup', '1', 1, 0.1, 0.2, 0.75, 1, 0, 0, 0), ('Plate', '1', 1, 0.0, 0.2, 0.75, 0.7071, 0, 0, 0.7071),
  ('Cup', '1', 2, 0.12, 0.21, 0.75, 1, 0, 0, 0), ('Mug', '7', 3, 1.5, -2, 0.9, 0, 0, 0, 1);"
v2_rows="INSERT INTO recorded_poses (objectId, setId, px, py, pz, qw, qx, qy, qz) VALUES
  (1, 1, 0.1, 0.2, 0.75, 1, 0, 0, 0), (2, 1, 0.0, 0.2, 0.75, 0.7071, 0, 0, 0.7071),
  (1, 2, 0.12, 0.21, 0.75, 1, 0, 0, 0), (3, 3, 1.5, -2, 0.9, 0, 0, 0, 1);"
seed() {  # seed NAME SQL
  sqlite3 "$asr/$1.sqlite" "$2"
}
seed v1 "$v1 $v1_rows"
seed v1_early "${v1/, ressourcePath TEXT/} $v1_rows"
seed v2 "$v2 $v2_rows"
seed v1_null_pose "$v1 $v1_rows UPDATE recorded_objects SET qx = NULL WHERE id = 2;"
seed v2_text_pose "$v2 $v2_rows UPDATE recorded_poses SET pz = 'high' WHERE id = 3;"
seed v2_dangling_object "$v2 $v2_rows INSERT INTO recorded_poses VALUES (9, 42, 1, 0, 0, 0, 1, 0, 0, 0);"
seed v2_dangling_set "$v2 $v2_rows INSERT INTO recorded_poses VALUES (9, 1, 77, 0, 0, 0, 1, 0, 0, 0);"
seed v1_null_pattern "$v1 $v1_rows INSERT INTO recorded_sets VALUES (5, NULL);"
seed v2_nan_blob "$v2 $v2_rows UPDATE recorded_poses SET px = 1e999, qw = X'00ff' WHERE id = 1;"
seed v2_no_poses_table "$common CREATE TABLE recorded_objects (id INTEGER PRIMARY KEY, type TEXT, observedId TEXT);"
seed empty_recording "$v2"

# --- fuzz_request_validation: selector byte, then the encoded request.
req=corpus/fuzz_request_validation
rm -f "$req"/*.bin
object() {  # object TYPE ID X Y
  echo "{ type: \"$1\" id: \"$2\" pose { position { x: $3 y: $4 z: 0.75 } orientation { w: 1 } } confidence: 0.9 }"
}
view="{ robot { x: 1 y: 2 yaw_deg: 90 pan_deg: 5 tilt_deg: -20 }
  camera_pose { position { x: 1 y: 2 z: 1.5 } orientation { w: 0.7071 z: 0.7071 } } object_types: \"Cup\" }"
camera="camera { fov_x_deg: 30 fov_y_deg: 20 near: 0.4 far: 1.5 lenses { y: -0.067 z: 0.04 }
  type_limits { key: \"Cup\" value { near: 0.3 far: 1.2 } } recognition_seconds { key: \"Cup\" value: 2 }
  object_radius { key: \"Cup\" value: 0.05 } }"
robot_model="robot_model { pan_min_deg: -30 pan_max_deg: 30 tilt_min_deg: -45 tilt_max_deg: 25
  base_to_pan_tilt { z: 1.486 } clearance: 0.5 }"
parameters="parameters { utility_weight: 60 base_travel_weight: 1 epsilon: 0.01 grid_radius: 2
  orientations: 8 max_iterations: 10 travel_sigma: 1 normal_angle_deg: 45 invalidation_angle_deg: 30 }"
encode() {  # encode NAME SELECTOR MESSAGE TEXT
  {
    printf "\\x$(printf %02x "$2")"
    protoc --proto_path="$root/proto" --encode="sightline.v1.$3" "$root"/proto/sightline/v1/*.proto <<<"$4"
  } >"$req/$1.bin"
}
encode recognize 0 RecognizeRequest "objects $(object Cup 1 0.1 0.2) objects $(object Plate 1 0 0.2)
  categories: \"breakfast\" model_versions { key: \"breakfast\" value: 3 } min_confidence: 0.5
  max_instances_per_category: -1 parameters { bin_size: 0.1 max_angle_deg: 30 }"
encode predict_poses 1 PredictPosesRequest "objects $(object Cup 1 0.1 0.2) categories: \"breakfast\"
  pose_budget: 500 seed: 7 min_confidence: 0.2 max_instances_per_category: 3"
encode next_best_view 2 NextBestViewRequest "environment: \"kitchen\" environment_version: 2
  robot { x: 1 y: 1 yaw_deg: 45 } $robot_model $camera $parameters
  poses { object { type: \"Cup\" id: \"1\" } pose { position { x: 2 y: 1 z: 0.8 } orientation { w: 1 } } weight: 0.8 category: \"breakfast\" }
  searched_views $view object_types { type: \"Cup\" symmetry: SYMMETRY_AXIAL normals { z: 1 } normals { x: 1 } }"
encode upload_header 3 UploadDemonstrationRequest "header { category: \"breakfast\" idempotency_key: \"k1\"
  source: \"fuzz seed\" snapshot_count: 2 object_types { type: \"Cup\" symmetry: SYMMETRY_AXIAL axis { y: 1 } } }"
encode upload_batch 3 UploadDemonstrationRequest "batch { snapshots { objects $(object Cup 1 0.1 0.2) objects $(object Plate 1 0 0.2) }
  snapshots { objects $(object Cup 1 0.12 0.21) } }"
encode learn 4 LearnRequest "category: \"breakfast\" strategy: TOPOLOGY_STRATEGY_OPTIMIZED optimizer: OPTIMIZER_HILL_CLIMBING
  seed: 3 time_budget_s: 60 max_evaluations: 100 false_positive_weight: 1 runtime_weight: 0.5
  parameters { bin_size: 0.1 max_angle_deg: 30 } object_types { type: \"Cup\" symmetry: SYMMETRY_AXIAL }"
encode learn_explicit 4 LearnRequest "category: \"breakfast\" strategy: TOPOLOGY_STRATEGY_EXPLICIT
  relations { a { type: \"Cup\" id: \"1\" } b { type: \"Plate\" id: \"1\" } }"
encode put_environment 5 PutEnvironmentRequest "environment { name: \"kitchen\" map { width: 4 height: 3 resolution: 0.5
  origin { position { x: -1 y: -1 } orientation { w: 0.9239 z: 0.3827 } }
  cells: \"\\x00\\x00\\x64\\xff\\x00\\x28\\x00\\x00\\x64\\x64\\x00\\x00\" } }"
encode start_search 6 StartSearchRequest "categories: \"breakfast\" environment: \"kitchen\" $robot_model $camera
  robot { x: 1 y: 1 } min_confidence: 0.85 completion: ALL_CATEGORIES $parameters pose_budget: 100 seed: 2
  objects $(object Cup 1 0.1 0.2) searched_views $view search_demonstrated_places: true"
encode report_detections 7 ReportDetectionsRequest "session_id: \"search-0123456789abcdef\" view $view
  objects $(object Cup 1 0.1 0.2)"
encode next_view 8 NextViewRequest "session_id: \"search-0123456789abcdef\" robot { x: 2 y: 0.5 yaw_deg: 180 }"
encode create_token 9 CreateTokenRequest "role: ROLE_ROBOT namespace: \"lab\" description: \"robot 1\""
# Selector 10 is a bearer secret as the authorization header carries it, not a message.
{
  printf '\x0a'
  printf 'sl_0123456789abcdef_%s' "$(printf '0123456789abcdef%.0s' 1 2 3 4)"
} >"$req/bearer_secret.bin"
du -sh corpus
