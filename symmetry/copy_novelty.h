// How much new data a symmetry's copies add to a batch of observations.
//
// A copy g·o teaches a policy shared by every agent something new only where
// the batch holds nothing like it. Where the batch is dense — formation
// change's episodes all start from one formation and drive nearly the same
// roundabout — a copy, like a fresh row, lands beside a row the batch already
// has; with random landmarks (navigation) both are states the batch has not
// seen.
//
// The measure: the median distance from a copy to its nearest batch row (the
// original counts: a copy equal to it adds nothing), over the median distance
// from a fresh row — one the batch does not hold, from the same policy — to
// its nearest batch row. ≈ 1: copies are as new as more data; ≈ 0: the batch
// had them. Euclidean on the raw observation. Pure function; thread-safe.
#pragma once

#include <Eigen/Core>

#include <limits>

#include "symmetry/group.h"
#include "symmetry/layout.h"

namespace pse::symmetry {

struct CopyNovelty {
  double copy_distance = 0;   // Median over the copies of the batch's rows.
  double fresh_distance = 0;  // Median over the fresh rows.
  // The median distance between a fresh row and a batch row drawn uniformly
  // (seeded): the data's own scale. fresh_distance far below it says the
  // batch is dense (its episodes alike): more rows of either kind land beside
  // rows it has.
  double spread = 0;
  int copies = 0, fresh = 0;  // Rows measured.
  // Copies whose nearest batch row is another agent (or the same one) in the
  // copied state: how much of what the copies hold each state holds itself.
  double same_state_share = 0;

  // NaN when the fresh rows are all in the batch already (no scale to compare with).
  double ratio() const {
    return fresh_distance > 0 ? copy_distance / fresh_distance : std::numeric_limits<double>::quiet_NaN();
  }
};

// `batch` and `fresh` are per-agent observations, (states · agents) × dim with
// each state's `agents` rows contiguous, each row with layout `row_layout`.
// Copies are made of every `stride`-th state of `batch`, fresh rows taken from
// every `stride`-th state of `fresh`: the cost is rows measured × batch rows.
// `fresh` should not hold the batch's rows (else fresh_distance is 0).
// Throws pse::Error on shapes that do not match.
CopyNovelty MeasureCopyNovelty(const Layout& row_layout, int agents, const Eigen::MatrixXf& batch,
                               const Eigen::MatrixXf& fresh, const GroupElement& g, int stride = 1);

}  // namespace pse::symmetry
