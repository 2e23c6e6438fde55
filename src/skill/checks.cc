#include "skill/checks.h"
#include "core/format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace saki::skill {

using core::Format;
namespace {

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

const Role* FindRole(const Proposal& p, const std::string& name) {
  for (const Role& r : p.roles) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

}  // namespace

std::vector<Assessment> AssessCandidate(const Proposal& proposal,
                                        const perception::ObjectTrack& track,
                                        const Candidate& candidate, const ObjectModel& object,
                                        const CheckOptions& options) {
  std::vector<Assessment> out;
  // Rest height: the median height over the samples 0.15–0.6 s before attach (the object at rest;
  // just before attach it may already be moving by a few millimetres).
  std::vector<double> rest;
  const int A = proposal.transport_first_sample;
  for (int k = 0; k < A; ++k) {
    const double before = track.frames[A].t - track.frames[k].t;
    if (before >= 0.15 && before <= 0.6) rest.push_back(track.frames[k].position.z());
  }
  if (rest.empty()) rest.push_back(track.frames[A].position.z());
  std::nth_element(rest.begin(), rest.begin() + rest.size() / 2, rest.end());
  const double z_rest = rest[rest.size() / 2];
  for (std::size_t i = 0; i < proposal.phases.size(); ++i) {
    const Phase& ph = proposal.phases[i];
    const Requirements& req = ph.requirements;
    const auto& positions = candidate.phase_positions[i];
    Assessment a;
    a.phase = ph.name;
    a.passed = true;
    auto fail = [&](const std::string& note) {
      a.passed = false;
      a.notes.push_back(note);
    };

    // Deviation from the source.
    double sum = 0;
    bool identical = true;
    for (int k = ph.first_sample; k <= ph.last_sample; ++k) {
      const Eigen::Vector3d& src = track.frames[k].position;
      const Eigen::Vector3d& cand = positions[k - ph.first_sample];
      identical = identical && cand == src;
      const double d = (cand - src).norm();
      a.max_deviation = std::max(a.max_deviation, d);
      sum += d * d;
    }
    a.rms_deviation = std::sqrt(sum / (ph.last_sample - ph.first_sample + 1));
    if (ph.motion.rule == MotionRule::kProtected) {
      if (!identical) fail("protected samples were changed");
    } else if (a.max_deviation > *ph.motion.max_deviation) {
      fail(Format("max deviation %.3f m exceeds the permitted %.3f m", a.max_deviation,
                  *ph.motion.max_deviation));
    }

    // Continuity with the previous phase at their shared sample.
    if (i > 0) {
      const Phase& prev = proposal.phases[i - 1];
      a.junction_position_gap =
          (candidate.phase_positions[i - 1].back() - positions.front()).norm();
      if (*a.junction_position_gap > options.junction_position_tolerance) {
        fail(Format("position jumps %.4f m at the junction (tolerance %.0e m)",
                    *a.junction_position_gap, options.junction_position_tolerance));
      }
      const auto pchip = [](const Phase& p) {
        return p.motion.rule == MotionRule::kAdjustable && p.motion.law == InterpolationLaw::kPchip;
      };
      if (pchip(ph) || pchip(prev)) {
        a.junction_velocity_gap =
            (candidate.end_velocity[i - 1] - candidate.start_velocity[i]).norm();
        if (*a.junction_velocity_gap > options.junction_velocity_tolerance) {
          fail(Format("velocity jumps %.3f m/s at the junction (tolerance %.2f m/s)",
                      *a.junction_velocity_gap, options.junction_velocity_tolerance));
        }
      }
    }

    // Requirements.
    if (req.clearance) {
      // Heights read as 5-sample centred averages (the sensor's noise would otherwise decide), the
      // rest height as the median before attach. The phase's highest point must clear it: a lift
      // ends at the clearance height, later phases must stay above it throughout.
      const bool is_lift = static_cast<int>(i) == 0;
      // Centred over neighbouring samples, not cut at the phase's ends: the source's samples for a
      // protected phase (which is the source), the candidate's for an adjustable one.
      std::vector<double> heights;
      const bool keep = ph.motion.rule == MotionRule::kProtected;
      const int first = proposal.transport_first_sample, last = proposal.transport_last_sample;
      for (int k = ph.first_sample; k <= ph.last_sample; ++k) {
        const int lo = std::max(keep ? 0 : first, k - 2);
        const int hi = std::min(keep ? static_cast<int>(track.frames.size()) - 1 : last, k + 2);
        double total = 0;
        for (int j = lo; j <= hi; ++j) {
          total += keep ? track.frames[j].position.z() : candidate.samples[j - first].position.z();
        }
        heights.push_back(total / (hi - lo + 1) - z_rest);
      }
      const double value =
          is_lift ? heights.back() : *std::min_element(heights.begin(), heights.end());
      RequirementCheck c{"clearance", value >= req.clearance->height - options.clearance_tolerance,
                         value, req.clearance->height};
      if (!c.passed) {
        fail(Format("clearance %.3f m above the start support, required %.3f m", value,
                    req.clearance->height));
      }
      a.requirements.push_back(c);
    }
    if (req.hold_orientation) {
      // Against the first observed orientation (axis, or the full rotation) of the phase.
      std::optional<Eigen::Vector3d> axis0;
      std::optional<Eigen::Quaterniond> q0;
      double worst = 0;
      int observed = 0;
      for (int k = ph.first_sample; k <= ph.last_sample; ++k) {
        const auto& f = track.frames[k];
        if (f.orientation) {
          const Eigen::Quaterniond q = f.orientation->normalized();
          if (!q0) q0 = q;
          worst = std::max(worst, q0->angularDistance(q));
          ++observed;
        } else if (f.axis) {
          if (!axis0) axis0 = *f.axis;
          worst = std::max(worst, Angle(*axis0, *f.axis));
          ++observed;
        }
      }
      RequirementCheck c{"hold_orientation", worst <= req.orientation_tolerance, worst,
                         req.orientation_tolerance};
      if (observed == 0)
        a.notes.push_back("hold_orientation: no orientation observed in the phase");
      if (!c.passed) {
        fail(Format("orientation changes by %.3f rad, permitted %.3f rad", worst,
                    req.orientation_tolerance));
      }
      a.requirements.push_back(c);
    }
    if (req.follow_source_orientation) {
      int mismatched = 0;
      for (int k = ph.first_sample; k <= ph.last_sample; ++k) {
        // candidate.samples holds one sample per transport sample, in order.
        const ReferenceSample& r = candidate.samples[k - proposal.transport_first_sample];
        const auto& f = track.frames[k];
        const bool same = f.rotation == r.rotation && f.axis == r.axis &&
                          ((!f.orientation && !r.orientation) ||
                           (f.orientation && r.orientation &&
                            f.orientation->coeffs() == r.orientation->coeffs()));
        mismatched += !same;
      }
      RequirementCheck c{"follow_source_orientation", mismatched == 0,
                         static_cast<double>(mismatched), 0.0};
      if (!c.passed) fail(std::to_string(mismatched) + " samples lost their source orientation");
      a.requirements.push_back(c);
    }
    if (req.contact_offset) {
      const ContactOffset& co = *req.contact_offset;
      const Role* surface = FindRole(proposal, co.surface_role);
      RequirementCheck c{"contact_offset", false, 0, co.tolerance};
      if (surface == nullptr || !surface->source_entity) {
        fail("contact_offset: role \"" + co.surface_role + "\" has no source entity");
      } else {
        const perception::TrackEntity& board = track.entity(*surface->source_entity);
        const Eigen::Vector3d n = board.pose.rotation().matrix().col(2);
        const Eigen::Vector3d plane = board.pose * Eigen::Vector3d(0, 0, 0.5 * board.size.z());
        const ContactFace& face = object.contact(co.face);
        double worst = 0, worst_angle = 0;
        int observed = 0;
        for (int k = ph.first_sample; k <= ph.last_sample; ++k) {
          const auto& f = track.frames[k];
          if (!f.orientation) continue;
          const Eigen::Matrix3d R = f.orientation->normalized().toRotationMatrix();
          const Eigen::Vector3d p_face =
              positions[k - ph.first_sample] + R * face.X_OC.translation();
          const Eigen::Vector3d n_face = R * face.X_OC.rotation().matrix().col(2);
          worst = std::max(worst, std::abs(n.dot(p_face - plane) - co.offset));
          worst_angle = std::max(worst_angle, Angle(n_face, -n));
          ++observed;
        }
        c.value = worst;
        c.passed = observed > 0 && worst <= co.tolerance &&
                   worst_angle <= options.contact_normal_tolerance;
        if (observed == 0) fail("contact_offset: no full orientation observed in the phase");
        if (worst > co.tolerance) {
          fail(Format("contact offset off by %.4f m (tolerance %.4f m)", worst, co.tolerance));
        }
        if (worst_angle > options.contact_normal_tolerance) {
          fail(Format("tool face tilts %.3f rad from the surface normal (tolerance %.3f rad)",
                      worst_angle, options.contact_normal_tolerance));
        }
      }
      a.requirements.push_back(c);
    }
    out.push_back(std::move(a));
  }
  return out;
}

Acceptance Decide(const std::vector<Phase>& phases, const std::vector<Assessment>& assessments,
                  const std::string& tool) {
  Acceptance acc;
  acc.tool = tool;
  for (const Phase& ph : phases) {
    const Assessment* found = nullptr;
    for (const Assessment& a : assessments) {
      if (a.phase == ph.name) found = &a;
    }
    if (found == nullptr) {
      acc.reasons.push_back("phase \"" + ph.name + "\" has no assessment");
    } else if (!found->passed) {
      for (const std::string& note : found->notes) {
        acc.reasons.push_back("phase \"" + ph.name + "\": " + note);
      }
      if (found->notes.empty()) acc.reasons.push_back("phase \"" + ph.name + "\" failed");
    }
  }
  acc.status = acc.reasons.empty() ? AcceptanceStatus::kAccepted : AcceptanceStatus::kRejected;
  return acc;
}

}  // namespace saki::skill
