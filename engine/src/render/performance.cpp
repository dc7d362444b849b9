#include "facelab/performance.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "facelab/error.h"
#include "random_streams.h"

namespace facelab {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A rise to `peak` over `attack` s, a hold, and a fall over `release` s, each smoothstep-shaped: C¹, with
// |second derivative| ≤ 6·peak / min(attack, release)².
struct Envelope {
  double start = 0, attack = 0, hold = 0, release = 0, peak = 0;
  double end() const { return start + attack + hold + release; }
  double at(double t) const {
    if (t <= start || t >= end()) return 0.0;
    const double s = t - start;
    if (s < attack) return peak * smoothstep(s / attack);
    if (s < attack + hold) return peak;
    return peak * (1.0 - smoothstep((s - attack - hold) / release));
  }
};

// Smooth bounded noise in [−1, 1]: three sinusoids of at most 0.25 Hz whose amplitudes sum to 1, so
// |s''| ≤ (2π·0.25)² = kMaxHeadAcceleration.
struct SmoothNoise {
  double amplitude[3], frequency[3], phase[3];
  explicit SmoothNoise(std::mt19937_64& rng) {
    double sum = 0;
    for (int i = 0; i < 3; ++i) {
      amplitude[i] = uniform(rng, 0.2, 1.0);
      frequency[i] = uniform(rng, 0.04, 0.25);
      phase[i] = uniform(rng, 0.0, 2.0 * kPi);
      sum += amplitude[i];
    }
    for (double& a : amplitude) a /= sum;
  }
  double at(double t) const {
    double s = 0;
    for (int i = 0; i < 3; ++i) s += amplitude[i] * std::sin(2.0 * kPi * frequency[i] * t + phase[i]);
    return s;
  }
};

// Blinks: both eyes close together, every 2–5 s, in 120–200 ms (40% closing, 60% opening).
std::vector<Envelope> blinks(std::uint64_t seed, double duration) {
  auto rng = random_stream(seed, "blinks");
  std::vector<Envelope> out;
  for (double t = uniform(rng, 0.3, 3.0); t < duration; t += uniform(rng, 2.0, 5.0)) {
    const double length = uniform(rng, 0.12, 0.2);
    out.push_back({t, 0.4 * length, 0.0, 0.6 * length, uniform(rng, 0.85, 1.0)});
  }
  return out;
}

// A syllable: the jaw opens to `amplitude` and closes again as amplitude·sin²(π·s) over its length.
struct Syllable {
  double start = 0, length = 0, amplitude = 0;
};

// Speech: phrases of 1–3 s separated by pauses of 0.4–1.5 s; within a phrase syllables at 3–6 Hz whose
// openings swell toward the middle of the phrase.
std::vector<Syllable> speech(std::uint64_t seed, double duration) {
  auto rng = random_stream(seed, "speech");
  std::vector<Syllable> out;
  for (double t = uniform(rng, 0.0, 1.0); t < duration;) {
    const double phrase = uniform(rng, 1.0, 3.0);
    for (double s = t; s < t + phrase;) {
      const double length = 1.0 / uniform(rng, 3.0, 6.0);
      const double middle = (s + 0.5 * length - t) / phrase;
      out.push_back({s, length, uniform(rng, 0.08, 0.4) * (0.6 + 0.4 * std::sin(kPi * std::clamp(middle, 0.0, 1.0)))});
      s += length;
    }
    t += phrase + uniform(rng, 0.4, 1.5);
  }
  return out;
}

double jaw_at(const std::vector<Syllable>& syllables, double t) {
  for (const Syllable& s : syllables)
    if (t > s.start && t < s.start + s.length) {
      const double x = std::sin(kPi * (t - s.start) / s.length);
      return s.amplitude * x * x;
    }
  return 0.0;
}

// Sparse expression events: a Poisson process of about one event per second picks an expression group
// (an _L/_R pair or a single expression); it is skipped when the group is still moving or when
// `max_active` events are under way, so a few expressions are active at a time and each channel holds at
// most one envelope (weights stay in [0, 1] without clamping, which would break smoothness).
struct Group {
  int left = -1, right = -1;  // right = -1 for a single expression
};

std::vector<std::vector<Envelope>> expression_events(const std::vector<Group>& groups, int channel_count,
                                                     std::uint64_t seed, double duration, int max_active) {
  auto rng = random_stream(seed, "expressions");
  std::vector<std::vector<Envelope>> channels(channel_count);
  std::vector<double> busy_until(groups.size(), -1e30);
  std::vector<double> active_ends;
  if (groups.empty()) return channels;
  for (double t = -1.0; t < duration; t += std::exponential_distribution<double>(1.0)(rng)) {
    const std::size_t g = std::uniform_int_distribution<std::size_t>(0, groups.size() - 1)(rng);
    Envelope e{t, uniform(rng, 0.15, 0.5), uniform(rng, 0.1, 1.2), uniform(rng, 0.25, 0.8), uniform(rng, 0.25, 0.9)};
    const bool both = uniform(rng, 0.0, 1.0) < 0.7;
    const bool right_only = !both && uniform(rng, 0.0, 1.0) < 0.5;
    const double other_peak = e.peak * uniform(rng, 0.8, 1.0);
    active_ends.erase(std::remove_if(active_ends.begin(), active_ends.end(), [t](double end) { return end <= t; }),
                      active_ends.end());
    if (busy_until[g] > t || static_cast<int>(active_ends.size()) >= max_active) continue;
    busy_until[g] = e.end();
    active_ends.push_back(e.end());
    const Group& group = groups[g];
    if (group.right < 0) {
      channels[group.left].push_back(e);
    } else {
      Envelope other = e;
      other.peak = other_peak;
      if (both || !right_only) channels[group.left].push_back(e);
      if (both) channels[group.right].push_back(other);
      else if (right_only) channels[group.right].push_back(e);
    }
  }
  return channels;
}

// mouthClose as a fraction (at most 0.8) of jawOpen, in its own sparse events.
std::vector<Envelope> closure_events(std::uint64_t seed, double duration) {
  auto rng = random_stream(seed, "mouthClose");
  std::vector<Envelope> out;
  for (double t = uniform(rng, 0.0, 3.0); t < duration;) {
    Envelope e{t, uniform(rng, 0.3, 0.6), uniform(rng, 0.2, 1.0), uniform(rng, 0.3, 0.6), uniform(rng, 0.3, 0.8)};
    out.push_back(e);
    t = e.end() + uniform(rng, 1.0, 4.0);
  }
  return out;
}

double sum_at(const std::vector<Envelope>& envelopes, double t) {
  double sum = 0;
  for (const Envelope& e : envelopes) sum += e.at(t);
  return sum;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

Performance generate_performance(const std::vector<std::string>& expressions, const PerformanceOptions& options) {
  if (options.frames < 0) throw Error(ErrorKind::kUsage, "a performance needs a frame count >= 0");
  if (!(options.fps > 0)) throw Error(ErrorKind::kUsage, "a performance needs fps > 0");
  if (options.max_active_expressions < 0) throw Error(ErrorKind::kUsage, "max_active_expressions must be >= 0");

  std::map<std::string, int> index;
  for (int i = 0; i < static_cast<int>(expressions.size()); ++i) index[expressions[i]] = i;
  auto find = [&](const std::string& name) { auto it = index.find(name); return it == index.end() ? -1 : it->second; };
  const int blink_left = find("eyeBlink_L"), blink_right = find("eyeBlink_R");
  const int jaw = find("jawOpen"), close = jaw >= 0 ? find("mouthClose") : -1;

  std::vector<Group> groups;
  for (int i = 0; i < static_cast<int>(expressions.size()); ++i) {
    const std::string& name = expressions[i];
    if (i == blink_left || i == blink_right || i == jaw || name == "mouthClose" || starts_with(name, "eyeLook"))
      continue;
    if (name.size() > 2 && name.compare(name.size() - 2, 2, "_R") == 0 &&
        index.count(name.substr(0, name.size() - 2) + "_L"))
      continue;  // joins its _L partner's group
    Group g{i, -1};
    if (name.size() > 2 && name.compare(name.size() - 2, 2, "_L") == 0)
      g.right = find(name.substr(0, name.size() - 2) + "_R");
    groups.push_back(g);
  }

  const double duration = options.frames / options.fps;
  const auto events = expression_events(groups, static_cast<int>(expressions.size()), options.seed, duration,
                                        options.max_active_expressions);
  const auto blink = blinks(options.seed, duration);
  const auto syllables = speech(options.seed, duration);
  const auto closure = closure_events(options.seed, duration);
  auto head_rng = random_stream(options.seed, "head");
  const SmoothNoise yaw(head_rng), pitch(head_rng), roll(head_rng), tx(head_rng), ty(head_rng), tz(head_rng);

  Performance p;
  p.expressions = expressions;
  p.frames.resize(options.frames);
  for (int f = 0; f < options.frames; ++f) {
    PerformanceFrame& frame = p.frames[f];
    const double t = f / options.fps;
    frame.time = t;
    frame.weights.assign(expressions.size(), 0.0f);
    for (std::size_t c = 0; c < expressions.size(); ++c) frame.weights[c] = static_cast<float>(sum_at(events[c], t));
    const float blink_weight = static_cast<float>(sum_at(blink, t));
    if (blink_left >= 0) frame.weights[blink_left] = blink_weight;
    if (blink_right >= 0) frame.weights[blink_right] = blink_weight;
    if (jaw >= 0) {
      frame.weights[jaw] = static_cast<float>(jaw_at(syllables, t));
      // Computed from the stored float so that mouthClose <= jawOpen holds exactly.
      if (close >= 0) frame.weights[close] = static_cast<float>(sum_at(closure, t)) * frame.weights[jaw];
    }

    frame.yaw_deg = options.yaw_deg + options.yaw_range_deg * yaw.at(t);
    frame.pitch_deg = options.pitch_range_deg * pitch.at(t);
    frame.roll_deg = options.roll_range_deg * roll.at(t);
    frame.pose.rotation = yaw_pitch_roll(frame.yaw_deg, frame.pitch_deg, frame.roll_deg);
    const Vec3& rest = options.rest_translation;
    frame.pose.translation = {rest[0] + options.translation_range * tx.at(t),
                              rest[1] + options.translation_range * ty.at(t),
                              rest[2] + options.translation_range * tz.at(t)};
  }
  return p;
}

}  // namespace facelab
