// How much new data a symmetry's copies add to a batch of observations.
//
// A copy g·o teaches a policy shared by every agent something only where the
// batch holds nothing like it. In a task whose states are themselves
// symmetric — formation change's square formation, where a quarter turn maps
// the robots onto each other — robot i's copy is (nearly) robot σ(i)'s own
// observation in the same state, already in the batch: PSE's copies then add
// nothing in expectation, whatever λ says. With random landmarks (navigation)
// a copy is a state the batch has not seen, as far from it as fresh data.
//
// The measure: the median distance from a copy to its nearest batch row (the
// original counts: a copy equal to it adds nothing), over the median distance
// from a fresh row — one the batch does not hold, from the same policy — to
// its nearest batch row. ≈ 1: copies are as new as more data; ≈ 0: the batch
// had them. Euclidean on the raw observation. Pure function; thread-safe.
#pragma once

#include <Eigen/Core>

#include "symmetry/group.h"
#include "symmetry/layout.h"

namespace pse::symmetry {

struct CopyNovelty {
  double copy_distance = 0;   // Median over the copies of the batch's rows.
  double fresh_distance = 0;  // Median over the fresh rows.
  // The median distance between a fresh row and a batch row drawn apart from
  // it: the data's own scale. fresh_distance far below it says the batch is
  // dense (its episodes alike), so that more rows of either kind add little.
  double spread = 0;
  int copies = 0, fresh = 0;  // Rows measured.
  // Copies whose nearest batch row is another agent (or the same one) in the
  // copied state: how much of what the copies hold each state holds itself.
  double same_state_share = 0;

  double ratio() const { return fresh_distance > 0 ? copy_distance / fresh_distance : 0; }
};

// `batch` and `fresh` are per-agent observations, (states · agents) × dim with
// each state's `agents` rows contiguous, each row with layout `row_layout`.
// Copies are made of every `stride`-th state of `batch`, fresh rows taken from
// every `stride`-th state of `fresh`: the cost is rows measured × batch rows.
// Throws pse::Error on shapes that do not match.
CopyNovelty MeasureCopyNovelty(const Layout& row_layout, int agents, const Eigen::MatrixXf& batch,
                               const Eigen::MatrixXf& fresh, const GroupElement& g, int stride = 1);

}  // namespace pse::symmetry
