#pragma once
// Head correction of a whole position file: every sensor of every sample re-expressed in the
// head frame (docs/head-frame.md). Used by `emalive solve --head-corrected`.
#include <string>

namespace emalive::cli {

struct HeadCorrectOptions {
  std::string layout;      // NAME|FILE.json; empty: layout.json beside `sweep`, else mngu0
  std::string sweep;       // the recording the positions came from; empty: the input itself
  std::string head_frame;  // HEADFRAME.json from `emalive biteplate`; empty: the reference rule
                           // applied to the first sample whose reference coils all have a pose
};

// Reads the positions in `in_pos` (Autokal frame), writes `out_pos` in the head frame, same
// format and header. rms and status ("extra") are copied; a sample whose head pose cannot be
// fitted (too few reference coils solved) gets NaN poses and status 0 (failed).
// Beside it, `out_pos` + ".headfit.tsv" reports the head fit of every sample: sample (0-based),
// fitted (1/0), reference residual rms and max (mm), reference coils used, and the names of
// reference coils flagged as drifting (comma-separated, "-" for none). A summary goes to stderr.
void writeHeadCorrected(const std::string& in_pos, const std::string& out_pos, const HeadCorrectOptions& options);

}  // namespace emalive::cli
