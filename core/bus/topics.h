// The topics of the pse service (DESIGN.md §2): one place for names and QoS.
#pragma once

#include "core/bus/topic.h"
#include "proto/replay.pb.h"
#include "proto/symmetry.pb.h"
#include "proto/trajectory.pb.h"
#include "proto/weights.pb.h"

namespace pse::bus::topics {

// Actors -> replay (and the quantifier, which samples saved sim states).
inline constexpr Topic<proto::TrajectoryChunk> kTrajectories{"pse_trajectories", QosProfile::kStream};
// Learners -> replay.
inline constexpr Topic<proto::SampleRequest> kSampleRequests{"pse_sample_requests", QosProfile::kStream};
// Replay -> learners.
inline constexpr Topic<proto::SampleBatch> kSampleBatches{"pse_sample_batches", QosProfile::kStream};
// On-policy actors -> replay: "I am here, this far" (replay/actor_credit.h).
inline constexpr Topic<proto::CreditRequest> kCreditRequests{"pse_credit_requests", QosProfile::kStream};
// Replay -> on-policy actors: rounds each may step. One message holds every grant.
inline constexpr Topic<proto::ActorCredit> kActorCredit{"pse_actor_credit", QosProfile::kLatest};
// Learner -> actors, quantifier, robots. Late joiners get the newest at once.
inline constexpr Topic<proto::WeightsSnapshot> kWeights{"pse_weights", QosProfile::kLatest};
// Quantifier -> learners, dashboards.
inline constexpr Topic<proto::SymmetryEstimate> kSymmetry{"pse_symmetry", QosProfile::kLatest};

}  // namespace pse::bus::topics
