#include "facelab/tracks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "facelab/error.h"
#include "facelab/log.h"

namespace facelab {
namespace {

using Box = std::array<double, 4>;

double iou(const Box& a, const Box& b) {
  const double w = std::min(a[2], b[2]) - std::max(a[0], b[0]);
  const double h = std::min(a[3], b[3]) - std::max(a[1], b[1]);
  if (w <= 0 || h <= 0) return 0;
  const double inter = w * h;
  const double all = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
  return all > 0 ? inter / all : 0;
}

double centre_x(const Box& b) { return 0.5 * (b[0] + b[2]); }

using Velocity = std::array<double, 2>;  // of a box's centre, pixels per frame

// The box moved on at constant velocity for `frames`, keeping its size: a face's box size changes slowly,
// and while a face is being occluded its box shrinks, which would extrapolate to nothing.
Box moved(const Box& b, const Velocity& v, double frames) {
  return {b[0] + frames * v[0], b[1] + frames * v[1], b[2] + frames * v[0], b[3] + frames * v[1]};
}

Velocity centre_velocity(const Box& from, const Box& to, double frames) {
  return {0.5 * (to[0] + to[2] - from[0] - from[2]) / frames, 0.5 * (to[1] + to[3] - from[1] - from[3]) / frames};
}

struct Observation {
  int frame_index;  // into LandmarkFile::frames
  int face;         // into that frame's faces
};

// An unbroken track: one face per frame where it was seen, with the state that predicts the next frame.
struct Track {
  int id = 0;
  std::vector<Observation> observations;
  Box box{};             // at the last observation
  Velocity velocity{};   // smoothed over observations
  std::vector<double> points;
  int last_frame = 0;    // plate frame number of the last observation

  int first_frame(const LandmarkFile& file) const { return file.frames[observations.front().frame_index].frame; }
  int length() const { return static_cast<int>(observations.size()); }
  const FaceLandmarks* face_on(const LandmarkFile& file, int frame_index) const {
    for (const Observation& o : observations)
      if (o.frame_index == frame_index) return &file.frames[frame_index].faces[o.face];
    return nullptr;
  }
};

// Mean distance of the detection's points to the track's last points moved by `shift`, over `scale`;
// 0 when they share no finite point (a layout without points, or an imported box).
double landmark_distance(const std::vector<double>& previous, const std::vector<double>& points, int dims,
                         double shift_u, double shift_v, double scale) {
  if (previous.size() != points.size() || dims < 2 || !(scale > 0)) return 0;
  double sum = 0;
  int count = 0;
  for (std::size_t i = 0; i + 1 < points.size(); i += dims) {
    if (!std::isfinite(previous[i]) || !std::isfinite(previous[i + 1]) || !std::isfinite(points[i]) ||
        !std::isfinite(points[i + 1]))
      continue;
    sum += std::hypot(points[i] - previous[i] - shift_u, points[i + 1] - previous[i + 1] - shift_v);
    ++count;
  }
  return count ? sum / count / scale : 0;
}

// Frame-to-frame linking, forward over the file.
std::vector<Track> link_tracks(const LandmarkFile& file, const TrackOptions& options) {
  std::vector<Track> tracks;
  std::vector<int> alive;  // indices into tracks
  for (int fi = 0; fi < static_cast<int>(file.frames.size()); ++fi) {
    const LandmarkFrame& frame = file.frames[fi];
    alive.erase(std::remove_if(alive.begin(), alive.end(),
                               [&](int t) { return frame.frame - tracks[t].last_frame - 1 > options.max_missing; }),
                alive.end());
    struct Pair {
      double cost;
      int track, face;
    };
    std::vector<Pair> pairs;
    for (int k : alive) {
      const Track& t = tracks[k];
      const double gap = frame.frame - t.last_frame;
      const Box p = moved(t.box, t.velocity, gap);
      const double scale = std::sqrt(std::max(0.0, (p[2] - p[0]) * (p[3] - p[1])));
      const double shift_u = 0.5 * (p[0] + p[2] - t.box[0] - t.box[2]);
      const double shift_v = 0.5 * (p[1] + p[3] - t.box[1] - t.box[3]);
      for (int f = 0; f < static_cast<int>(frame.faces.size()); ++f) {
        const FaceLandmarks& face = frame.faces[f];
        const double cost = 1 - iou(p, face.box) +
                            options.landmark_weight *
                                landmark_distance(t.points, face.points, file.dimensions, shift_u, shift_v, scale);
        if (cost <= options.max_cost) pairs.push_back({cost, k, f});
      }
    }
    // Greedy by cost: the best-fitting pair first, so a detection goes to its own track whenever that one
    // is in gate, and a track left without its face coasts instead of taking a neighbour's.
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
      return a.cost != b.cost ? a.cost < b.cost : a.track != b.track ? a.track < b.track : a.face < b.face;
    });
    std::vector<bool> face_taken(frame.faces.size(), false);
    std::set<int> track_taken;
    auto observe = [&](Track& t, int f) {
      const FaceLandmarks& face = frame.faces[f];
      if (!t.observations.empty()) {
        const Velocity v = centre_velocity(t.box, face.box, frame.frame - t.last_frame);
        for (int c = 0; c < 2; ++c) t.velocity[c] = t.observations.size() == 1 ? v[c] : 0.5 * (t.velocity[c] + v[c]);
      }
      t.observations.push_back({fi, f});
      t.box = face.box;
      t.points = face.points;
      t.last_frame = frame.frame;
    };
    for (const Pair& p : pairs) {
      if (face_taken[p.face] || track_taken.count(p.track)) continue;
      face_taken[p.face] = true;
      track_taken.insert(p.track);
      observe(tracks[p.track], p.face);
    }
    for (int f = 0; f < static_cast<int>(frame.faces.size()); ++f) {
      if (face_taken[f]) continue;
      Track t;
      t.id = static_cast<int>(tracks.size()) + 1;
      observe(t, f);
      alive.push_back(static_cast<int>(tracks.size()));
      tracks.push_back(std::move(t));
    }
  }
  return tracks;
}

// Which tracks make up each actor.
class ActorLinks {
 public:
  ActorLinks(const LandmarkFile& file, const std::vector<Track>& tracks, std::size_t actors)
      : file_(file), tracks_(tracks), owner_(tracks.size(), -1), members_(actors) {}

  bool free(int track) const { return owner_[track] < 0; }
  bool empty(int actor) const { return members_[actor].empty(); }
  void take(int actor, int track) {
    owner_[track] = actor;
    members_[actor].push_back(track);
  }
  const std::vector<int>& members(int actor) const { return members_[actor]; }
  const FaceLandmarks& face(const Observation& o) const { return file_.frames[o.frame_index].faces[o.face]; }
  int owner(int track) const { return owner_[track]; }

  // Whether `track` is seen on a frame within the span of one of the actor's tracks.
  bool overlaps(int actor, int track) const {
    const Track& t = tracks_[track];
    for (int m : members_[actor]) {
      const Track& o = tracks_[m];
      if (t.first_frame(file_) <= o.last_frame && o.first_frame(file_) <= t.last_frame) return true;
    }
    return false;
  }

  // How far the track's near end lies from where the actor's track across the gap predicts it (constant
  // velocity over the gap, either way in time): the centre distance in predicted box sizes plus the
  // log of the size ratio.
  double relink_cost(int actor, int track) const {
    const Track& t = tracks_[track];
    double best = std::numeric_limits<double>::infinity();
    for (int m : members_[actor]) {
      const Track& o = tracks_[m];
      const bool after = t.first_frame(file_) > o.last_frame;
      const Observation& near = after ? t.observations.front() : t.observations.back();
      const Observation& other = after ? o.observations.back() : o.observations.front();
      const double gap = file_.frames[near.frame_index].frame - file_.frames[other.frame_index].frame;
      const Box predicted = moved(face(other).box, after ? o.velocity : start_velocity(o), gap);
      const Box& seen = face(near).box;
      const double size = std::sqrt(std::max(1e-9, (predicted[2] - predicted[0]) * (predicted[3] - predicted[1])));
      const double seen_size = std::sqrt(std::max(1e-9, (seen[2] - seen[0]) * (seen[3] - seen[1])));
      const double distance = std::hypot(0.5 * (seen[0] + seen[2] - predicted[0] - predicted[2]),
                                         0.5 * (seen[1] + seen[3] - predicted[1] - predicted[3]));
      best = std::min(best, distance / size + std::abs(std::log(seen_size / size)));
    }
    return best;
  }

  // The velocity over the track's first observations (up to three), as Track::velocity is at its end.
  Velocity start_velocity(const Track& t) const {
    if (t.observations.size() < 2) return {0, 0};
    const Observation& first = t.observations.front();
    const Observation& later = t.observations[std::min<std::size_t>(2, t.observations.size() - 1)];
    return centre_velocity(face(first).box, face(later).box,
                           file_.frames[later.frame_index].frame - file_.frames[first.frame_index].frame);
  }

 private:
  const LandmarkFile& file_;
  const std::vector<Track>& tracks_;
  std::vector<int> owner_;
  std::vector<std::vector<int>> members_;
};

// A file shorter than min_track_frames (a single image) still has real tracks.
int min_length(const LandmarkFile& file, const TrackOptions& options) {
  return std::max(1, std::min(options.min_track_frames, static_cast<int>(file.frames.size())));
}

// The real tracks (long enough) seen on frame fi that satisfy `wanted`.
template <typename Wanted>
std::vector<int> tracks_on(const LandmarkFile& file, const std::vector<Track>& tracks, int fi, int min_length,
                           Wanted wanted) {
  std::vector<int> seen;
  for (int t = 0; t < static_cast<int>(tracks.size()); ++t)
    if (tracks[t].length() >= min_length && wanted(t) && tracks[t].face_on(file, fi)) seen.push_back(t);
  return seen;
}

TrackAssignment assign(LandmarkFile& file, const std::vector<Track>& tracks, const std::vector<TrackedActor>& actors,
                       const TrackOptions& options) {
  std::set<std::string> names;
  for (const TrackedActor& a : actors)
    if (!names.insert(a.name).second) throw Error(ErrorKind::kUsage, "actor '" + a.name + "' is named twice");

  ActorLinks links(file, tracks, actors.size());
  std::vector<int> unseeded;
  for (int a = 0; a < static_cast<int>(actors.size()); ++a) {
    const auto& hint = actors[a].hint;
    int seed = -1;
    if (hint) {
      const auto frame = std::find_if(file.frames.begin(), file.frames.end(),
                                      [&](const LandmarkFrame& f) { return f.frame == hint->frame; });
      double best = options.min_hint_iou;
      for (int t = 0; frame != file.frames.end() && t < static_cast<int>(tracks.size()); ++t) {
        const FaceLandmarks* face = tracks[t].face_on(file, static_cast<int>(frame - file.frames.begin()));
        if (face && links.free(t) && iou(face->box, hint->box) >= best) best = iou(face->box, hint->box), seed = t;
      }
      if (seed < 0)
        log::warning("actor '", actors[a].name, "': no face on frame ", hint->frame,
                     " overlaps its hint box; it is ordered left to right with the actors without a hint");
    }
    if (seed >= 0)
      links.take(a, seed);
    else
      unseeded.push_back(a);
  }

  // Actors without a (matching) hint: left to right on the first frame where that many free tracks are seen,
  // the longest ones where more are; else on the frame that shows the most.
  if (!unseeded.empty()) {
    const auto is_free = [&](int t) { return links.free(t); };
    std::vector<int> chosen;
    for (int fi = 0; fi < static_cast<int>(file.frames.size()); ++fi) {
      std::vector<int> seen = tracks_on(file, tracks, fi, min_length(file, options), is_free);
      if (seen.size() <= chosen.size()) continue;
      std::stable_sort(seen.begin(), seen.end(),
                       [&](int a, int b) { return tracks[a].length() > tracks[b].length(); });
      if (seen.size() > unseeded.size()) seen.resize(unseeded.size());
      std::sort(seen.begin(), seen.end(), [&](int a, int b) {
        return centre_x(tracks[a].face_on(file, fi)->box) < centre_x(tracks[b].face_on(file, fi)->box);
      });
      chosen = seen;
      if (chosen.size() == unseeded.size()) break;
    }
    for (std::size_t k = 0; k < chosen.size(); ++k) links.take(unseeded[k], chosen[k]);
  }

  // Tracks that continue an actor after a drop-out longer than the prediction bridges.
  for (;;) {
    double best = options.relink_max_cost;
    int best_actor = -1, best_track = -1;
    for (int t = 0; t < static_cast<int>(tracks.size()); ++t) {
      if (!links.free(t) || tracks[t].length() < min_length(file, options)) continue;
      for (int a = 0; a < static_cast<int>(actors.size()); ++a) {
        if (links.empty(a) || links.overlaps(a, t)) continue;
        const double cost = links.relink_cost(a, t);
        if (cost <= best) best = cost, best_actor = a, best_track = t;
      }
    }
    if (best_actor < 0) break;
    links.take(best_actor, best_track);
  }

  TrackAssignment result;
  for (LandmarkFrame& frame : file.frames)
    for (FaceLandmarks& face : frame.faces) face.actor.reset();
  for (int t = 0; t < static_cast<int>(tracks.size()); ++t)
    for (const Observation& o : tracks[t].observations) {
      FaceLandmarks& face = file.frames[o.frame_index].faces[o.face];
      face.track = tracks[t].id;
      if (links.owner(t) >= 0) face.actor = actors[links.owner(t)].name;
    }
  for (int a = 0; a < static_cast<int>(actors.size()); ++a) {
    ActorTrack actor;
    actor.name = actors[a].name;
    std::vector<int> members = links.members(a);
    std::sort(members.begin(), members.end(),
              [&](int x, int y) { return tracks[x].first_frame(file) < tracks[y].first_frame(file); });
    for (int t : members) actor.tracks.push_back(tracks[t].id);
    for (const LandmarkFrame& frame : file.frames)
      (actor_face(frame, actor.name) ? actor.frames : actor.missing_frames).push_back(frame.frame);
    if (actor.frames.empty()) log::warning("actor '", actor.name, "': no face in any frame");
    result.actors.push_back(std::move(actor));
  }
  for (const LandmarkFrame& frame : file.frames)
    for (const FaceLandmarks& face : frame.faces) result.unassigned_faces += face.actor ? 0 : 1;
  return result;
}

}  // namespace

TrackAssignment assign_tracks(LandmarkFile& file, const std::vector<TrackedActor>& actors,
                              const TrackOptions& options) {
  return assign(file, link_tracks(file, options), actors, options);
}

TrackAssignment assign_tracks_left_to_right(LandmarkFile& file, const TrackOptions& options) {
  const std::vector<Track> tracks = link_tracks(file, options);
  std::size_t count = 0;
  for (int fi = 0; fi < static_cast<int>(file.frames.size()); ++fi)
    count = std::max(count, tracks_on(file, tracks, fi, min_length(file, options), [](int) { return true; }).size());
  std::vector<TrackedActor> actors(count);
  for (std::size_t a = 0; a < count; ++a) actors[a].name = "face" + std::to_string(a + 1);
  return assign(file, tracks, actors, options);
}

namespace {

Box to_box(const FaceBox& b) { return {b.x0, b.y0, b.x1, b.y1}; }

// The box moved and scaled as the points moved from `before` to `after` (their centroid, and the RMS distance
// from it); `box` unchanged when they share fewer than three finite points.
Box moved_with_points(const Box& box, const std::vector<double>& before, const std::vector<double>& after, int dims) {
  double mean_before[2] = {0, 0}, mean_after[2] = {0, 0};
  int count = 0;
  const auto finite = [&](std::size_t i) {
    return std::isfinite(before[i]) && std::isfinite(before[i + 1]) && std::isfinite(after[i]) &&
           std::isfinite(after[i + 1]);
  };
  for (std::size_t i = 0; i + 1 < after.size() && i + 1 < before.size(); i += dims)
    if (finite(i)) {
      for (int c = 0; c < 2; ++c) mean_before[c] += before[i + c], mean_after[c] += after[i + c];
      ++count;
    }
  if (count < 3) return box;
  for (int c = 0; c < 2; ++c) mean_before[c] /= count, mean_after[c] /= count;
  double spread_before = 0, spread_after = 0;
  for (std::size_t i = 0; i + 1 < after.size() && i + 1 < before.size(); i += dims)
    if (finite(i)) {
      spread_before += std::hypot(before[i] - mean_before[0], before[i + 1] - mean_before[1]);
      spread_after += std::hypot(after[i] - mean_after[0], after[i + 1] - mean_after[1]);
    }
  const double k = spread_before > 0 ? spread_after / spread_before : 1;
  return {mean_after[0] + k * (box[0] - mean_before[0]), mean_after[1] + k * (box[1] - mean_before[1]),
          mean_after[0] + k * (box[2] - mean_before[0]), mean_after[1] + k * (box[3] - mean_before[1])};
}

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

FaceFinder::FaceFinder(LandmarkDetector& detector, std::vector<TrackedActor> actors, FaceSearchOptions options)
    : detector_(detector), actors_(std::move(actors)), options_(options) {}

std::vector<FaceBox> FaceFinder::search_around(const RgbImageView& image, const Box& box) {
  const double half = 0.5 * options_.region_scale * std::max(box[2] - box[0], box[3] - box[1]);
  const double cx = 0.5 * (box[0] + box[2]), cy = 0.5 * (box[1] + box[3]);
  ++region_searches_;
  return detector_.detect(image, FaceBox{cx - half, cy - half, cx + half, cy + half, 1});
}

FaceFinder::Followed FaceFinder::landmarks_from_box(const RgbImageView& image, const FaceBox& box,
                                                    const Followed* before, const Box& expected) {
  // Tracking mode where the box is where the face of the frame before was expected.
  const bool tracking = before && iou(to_box(box), expected) >= options_.tracking_min_iou && all_finite(before->face.points);
  const std::vector<float> points_before =
      tracking ? std::vector<float>(before->face.points.begin(), before->face.points.end()) : std::vector<float>{};
  const LandmarkPrediction p = detector_.predict(image, box, tracking ? &points_before : nullptr);
  Followed followed;
  FaceLandmarks& face = followed.face;
  face.box = to_box(box);
  face.presence = p.presence ? double(*p.presence) : box.score;
  followed.plugin_presence = p.presence.has_value();
  face.points.assign(p.points.begin(), p.points.end());
  face.confidence.assign(p.confidence.begin(), p.confidence.end());
  const int dims = detector_.info().dimensions;
  for (std::size_t i = 0; i < p.confidence.size(); ++i)
    if (p.confidence[i] == 0.0f)
      std::fill_n(face.points.begin() + static_cast<std::ptrdiff_t>(i) * dims, dims, std::nan(""));
  return followed;
}

std::vector<FaceLandmarks> FaceFinder::find(int frame, const RgbImageView& image) {
  const int dims = detector_.info().dimensions;
  const double gap = previous_.empty() ? 1.0 : static_cast<double>(frame - previous_frame_);
  std::vector<Followed> found;
  const auto known = [&](const Box& b) {
    return std::any_of(found.begin(), found.end(),
                       [&](const Followed& f) { return iou(f.face.box, b) >= options_.tracking_min_iou; });
  };
  bool missed = false;
  for (const Followed& before : previous_) {
    const Box expected = moved(before.face.box, before.velocity, gap);
    std::optional<Followed> now;
    // Tracking mode first: the plugin's presence says whether the face is still there.
    if (before.plugin_presence && before.face.presence && *before.face.presence >= options_.min_presence &&
        all_finite(before.face.points)) {
      const std::vector<float> points_before(before.face.points.begin(), before.face.points.end());
      const LandmarkPrediction p = detector_.predict(
          image, FaceBox{expected[0], expected[1], expected[2], expected[3], 1}, &points_before);
      if (p.presence && *p.presence >= options_.min_presence &&
          std::all_of(p.confidence.begin(), p.confidence.end(), [](float c) { return c > 0; })) {
        now.emplace();
        now->face.points.assign(p.points.begin(), p.points.end());
        now->face.confidence.assign(p.confidence.begin(), p.confidence.end());
        now->face.presence = *p.presence;
        now->plugin_presence = true;
        now->face.box = moved_with_points(before.face.box, before.face.points, now->face.points, dims);
      }
    }
    if (!now) {
      // The face searched for in its region: of the boxes there, the one nearest where it was expected.
      const std::vector<FaceBox> boxes = search_around(image, expected);
      const FaceBox* best = nullptr;
      double best_distance = 0;
      for (const FaceBox& b : boxes) {
        const double d = std::hypot(0.5 * (b.x0 + b.x1 - expected[0] - expected[2]),
                                    0.5 * (b.y0 + b.y1 - expected[1] - expected[3]));
        if (!best || d < best_distance) best = &b, best_distance = d;
      }
      if (best && !known(to_box(*best))) now = landmarks_from_box(image, *best, &before, expected);
    }
    if (!now) {
      missed = true;
      continue;
    }
    if (known(now->face.box)) continue;
    const Box& b = now->face.box;
    const std::array<double, 2> v{0.5 * (b[0] + b[2] - before.face.box[0] - before.face.box[2]) / gap,
                                  0.5 * (b[1] + b[3] - before.face.box[1] - before.face.box[3]) / gap};
    for (int c = 0; c < 2; ++c) now->velocity[c] = 0.5 * (before.velocity[c] + v[c]);
    found.push_back(std::move(*now));
  }
  // An actor's hint on its frame: the face there is searched for before the whole frame.
  for (const TrackedActor& actor : actors_) {
    if (!actor.hint || actor.hint->frame != frame || known(actor.hint->box)) continue;
    const FaceBox* best = nullptr;
    const std::vector<FaceBox> boxes = search_around(image, actor.hint->box);
    for (const FaceBox& b : boxes)
      if (iou(to_box(b), actor.hint->box) > 0 && (!best || iou(to_box(b), actor.hint->box) > iou(to_box(*best), actor.hint->box)))
        best = &b;
    if (best && !known(to_box(*best))) found.push_back(landmarks_from_box(image, *best, nullptr, {}));
  }
  if (missed || found.size() < actors_.size() || frame - last_full_search_ >= options_.full_search_every) {
    last_full_search_ = frame;
    ++full_searches_;
    for (const FaceBox& b : detector_.detect(image)) {
      if (known(to_box(b))) continue;
      const Followed* before = nullptr;
      Box expected{};
      for (const Followed& p : previous_)
        if (iou(to_box(b), moved(p.face.box, p.velocity, gap)) >= options_.tracking_min_iou)
          before = &p, expected = moved(p.face.box, p.velocity, gap);
      found.push_back(landmarks_from_box(image, b, before, expected));
    }
  }
  std::sort(found.begin(), found.end(), [](const Followed& a, const Followed& b) {
    return a.face.box[0] + a.face.box[2] < b.face.box[0] + b.face.box[2];
  });
  previous_ = found;
  previous_frame_ = frame;
  std::vector<FaceLandmarks> faces;
  for (Followed& f : found) faces.push_back(std::move(f.face));
  return faces;
}

const FaceLandmarks* actor_face(const LandmarkFrame& frame, const std::string& actor) {
  for (const FaceLandmarks& face : frame.faces)
    if (face.actor && *face.actor == actor) return &face;
  return nullptr;
}

}  // namespace facelab
