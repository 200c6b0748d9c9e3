// slowmark landmarks: the minimal-supervision pipeline of ICIAP 2022 §3.1 and §3.3, one verb
// per file: define (cli_landmarks_define.cpp), label (cli_landmarks_label.cpp), train
// (cli_landmarks_train.cpp), detect and views (cli_landmarks_detect.cpp), check
// (cli_landmarks_check.cpp). docs/landmarks.md describes the files.
#include "tools/cli_common.h"

namespace slowmark::cli {

void AddLandmarksCommand(CLI::App& app) {
  CLI::App* group = app.add_subcommand(
      "landmarks",
      "Learn landmarks from anchors with minimal supervision (ICIAP 2022 §3.1, §3.3):\n"
      "define a landmark once, label it in every frame, train a detector, detect, extract views.");
  group->require_subcommand(1);

  AddLandmarksDefineCommand(group);
  AddLandmarksLabelCommand(group);
  AddLandmarksTrainCommand(group);
  AddLandmarksDetectCommands(group);
  AddLandmarksCheckCommand(group);
}

}  // namespace slowmark::cli
