#include "tools/cli_common.h"

#include "core/progress.h"

namespace slowmark::cli {

void SetQuiet(bool quiet) { DefaultProgressOptions().quiet = quiet; }

}  // namespace slowmark::cli
