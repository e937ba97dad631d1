// `bag:` reader: ROS bag v2 through rosbag_storage (RealSense layout or explicit topics).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <regex>
#include <set>

#include <fmt/format.h>
#include <geometry_msgs/Transform.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <spdlog/spdlog.h>
#include <std_msgs/Float32.h>

#include "bag_records.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/io/bag.hpp"

namespace probgrasp::io {
namespace {

void openBag(rosbag::Bag& bag, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throwDataError(path, "", "bag file does not exist");
  if (std::filesystem::is_directory(path, ec)) throwDataError(path, "", "is a folder, not a bag file");
  detail::checkBagRecords(path);  // every declared length, before rosbag trusts them
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throwDataError(path, "", std::string("not a readable ROS bag v2 (truncated or corrupt?): ") + e.what());
  }
}

struct Topics {
  std::string depth, info, unit;
  std::string colour, colour_info;  ///< empty when the bag has no colour stream
  std::string depth_tf, colour_tf;  ///< RealSense extrinsics (geometry_msgs/Transform), may be empty
};

/// Fills the colour and extrinsics topics that exist in `types`.
void findColourTopics(Topics& t, const std::map<std::string, std::string>& types, const DatasetSpec& spec) {
  const auto has = [&](const std::string& topic, const char* type) {
    const auto it = types.find(topic);
    return it != types.end() && it->second == type;
  };
  if (spec.has("colour_topic")) {
    t.colour = spec.get("colour_topic");
    if (!types.count(t.colour)) throwDataError(spec.path, t.colour, "colour topic not in the bag");
    if (!has(t.colour, "sensor_msgs/Image"))
      throwDataError(spec.path, t.colour, "is " + types.at(t.colour) + ", not sensor_msgs/Image");
  } else {
    static const std::regex rs(R"(^(/device_\d+/sensor_\d+)/Color_0/image/data$)");
    for (const auto& [topic, type] : types) {
      std::smatch m;
      if (type == "sensor_msgs/Image" && std::regex_match(topic, m, rs)) {
        t.colour = topic;
        const std::string base = m[1].str() + "/Color_0";
        if (has(base + "/info/camera_info", "sensor_msgs/CameraInfo")) t.colour_info = base + "/info/camera_info";
        if (has(base + "/tf/0", "geometry_msgs/Transform")) t.colour_tf = base + "/tf/0";
        break;
      }
    }
  }
  const auto slash = t.depth.rfind("/image/data");
  if (slash != std::string::npos) {
    const std::string tf = t.depth.substr(0, slash) + "/tf/0";
    if (has(tf, "geometry_msgs/Transform")) t.depth_tf = tf;
  }
}

// RealSense layout: /device_0/sensor_N/Depth_0/image/data and its siblings.
Topics findTopics(const rosbag::Bag& bag, const DatasetSpec& spec) {
  Topics t;
  std::map<std::string, std::string> types;
  rosbag::View all(bag);
  for (const auto* c : all.getConnections()) types[c->topic] = c->datatype;
  if (spec.has("depth_topic")) {
    t.depth = spec.get("depth_topic");
    if (!spec.has("info_topic"))
      throwUsageError("bag: info_topic", "needed with depth_topic (a sensor_msgs/CameraInfo topic)");
    t.info = spec.get("info_topic");
  } else {
    static const std::regex rs(R"(^(/device_\d+/sensor_\d+)/Depth_0/image/data$)");
    for (const auto& [topic, type] : types) {
      std::smatch m;
      if (std::regex_match(topic, m, rs)) {
        t.depth = topic;
        t.info = m[1].str() + "/Depth_0/info/camera_info";
        t.unit = m[1].str() + "/option/Depth Units/value";
        break;
      }
    }
    if (t.depth.empty())
      throwDataError(
          spec.path, "topics",
          "no RealSense depth topic /device_0/sensor_N/Depth_0/image/data; give ?depth_topic=...&info_topic=...");
  }
  if (!types.count(t.depth)) throwDataError(spec.path, t.depth, "topic not in the bag");
  if (types[t.depth] != "sensor_msgs/Image")
    throwDataError(spec.path, t.depth, "is " + types[t.depth] + ", not sensor_msgs/Image");
  if (!types.count(t.info)) throwDataError(spec.path, t.info, "camera_info topic not in the bag");
  if (types[t.info] != "sensor_msgs/CameraInfo")
    throwDataError(spec.path, t.info, "is " + types[t.info] + ", not sensor_msgs/CameraInfo");
  if (!t.unit.empty() && (!types.count(t.unit) || types[t.unit] != "std_msgs/Float32")) t.unit.clear();
  findColourTopics(t, types, spec);
  return t;
}

double stampOf(const sensor_msgs::Image& img, const rosbag::MessageInstance& m) {
  const double h = img.header.stamp.toSec();
  return h > 0 ? h : m.getTime().toSec();
}

struct FrameRef {
  ros::Time record_time;   ///< where the message sits in the bag
  int same_time_rank = 0;  ///< among messages of the topic with the same record time
  double stamp_s = 0;
  Transform T_W_C = Transform::Identity();
  long colour = -1;  ///< index into the colour messages, -1 = none within the tolerance
};

/// Where a message sits in the bag (record time + rank among equal record times) and its stamp.
struct MessageRef {
  ros::Time record_time;
  int same_time_rank = 0;
  double stamp_s = 0;
};

/// rgb8 / bgr8 into an Rgb8 image (other encodings: DataError naming the field).
ColorImage toColour(const sensor_msgs::Image& img, const std::string& where) {
  const bool rgb = img.encoding == "rgb8", bgr = img.encoding == "bgr8";
  if (!rgb && !bgr) throwDataError(where, "encoding", "'" + img.encoding + "': expected rgb8 or bgr8");
  if (img.width == 0 || img.height == 0 || img.step < img.width * 3 ||
      img.data.size() < static_cast<size_t>(img.step) * img.height)
    throwDataError(
        where, "data",
        fmt::format("{}x{} colour image with step {} but {} bytes", img.width, img.height, img.step, img.data.size()));
  ColorImage c(static_cast<int>(img.width), static_cast<int>(img.height));
  for (uint32_t v = 0; v < img.height; ++v) {
    const uint8_t* row = img.data.data() + static_cast<size_t>(v) * img.step;
    for (uint32_t u = 0; u < img.width; ++u) {
      const uint8_t* p = row + 3 * u;
      c(static_cast<int>(u), static_cast<int>(v)) = rgb ? Rgb8{p[0], p[1], p[2]} : Rgb8{p[2], p[1], p[0]};
    }
  }
  return c;
}

Transform fromRosTransform(const geometry_msgs::Transform& t, const std::string& source) {
  return transformFromXyzQuat({t.translation.x, t.translation.y, t.translation.z},
                              {t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w}, source, "rotation");
}

std::string describeTransform(const Transform& T) {
  const Eigen::Matrix3d& R = T.linear();
  return fmt::format(
      "R [{:.9g} {:.9g} {:.9g}; {:.9g} {:.9g} {:.9g}; {:.9g} {:.9g} {:.9g}] | t [{:.9g} {:.9g} {:.9g}] m", R(0, 0),
      R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2), T.translation().x(), T.translation().y(),
      T.translation().z());
}

DepthImage toDepth(const sensor_msgs::Image& img, double unit_m, const std::string& where) {
  const bool u16 = img.encoding == "16UC1" || img.encoding == "mono16";
  const bool f32 = img.encoding == "32FC1";
  if (!u16 && !f32) throwDataError(where, "encoding", "'" + img.encoding + "': expected 16UC1, mono16 or 32FC1");
  const size_t bpp = u16 ? 2 : 4;
  if (img.width == 0 || img.height == 0 || img.step < img.width * bpp ||
      img.data.size() < static_cast<size_t>(img.step) * img.height)
    throwDataError(
        where, "data",
        fmt::format("{}x{} image with step {} but {} bytes", img.width, img.height, img.step, img.data.size()));
  DepthImage d(static_cast<int>(img.width), static_cast<int>(img.height));
  const bool swap = img.is_bigendian != 0;
  for (uint32_t v = 0; v < img.height; ++v) {
    const uint8_t* row = img.data.data() + static_cast<size_t>(v) * img.step;
    for (uint32_t u = 0; u < img.width; ++u) {
      uint8_t b[4];
      std::memcpy(b, row + u * bpp, bpp);
      if (swap) std::reverse(b, b + bpp);
      float z;
      if (u16) {
        uint16_t c;
        std::memcpy(&c, b, 2);
        z = static_cast<float>(c * unit_m);
      } else {
        std::memcpy(&z, b, 4);
        if (!std::isfinite(z) || z < 0) z = 0;
      }
      d(static_cast<int>(u), static_cast<int>(v)) = z;
    }
  }
  return d;
}

class BagSequence : public Sequence {
 public:
  explicit BagSequence(const DatasetSpec& spec) : path_(spec.path) {
    spec.allowOnly({"poses", "pose_tolerance_s", "depth_topic", "info_topic", "depth_unit_m", "pose_format", "robot",
                    "handeye", "colour_topic", "colour_tolerance_s"});
    openBag(bag_, path_);
    try {
      load(spec);
    } catch (const rosbag::BagException& e) {
      throwDataError(path_, "", std::string("corrupt bag: ") + e.what());
    }
  }
  const SequenceMetadata& metadata() const override { return meta_; }
  const Intrinsics& intrinsics() const override { return k_; }
  size_t size() const override { return frames_.size(); }
  const Scene& scene() const override { return scene_; }

  DepthFrame frame(size_t i) const override {
    if (i >= frames_.size()) throw std::out_of_range("bag frame index");
    const FrameRef& f = frames_[i];
    const std::string where = path_ + ": " + topics_.depth + " @" + fmt::format("{:.6f}", f.stamp_s);
    sensor_msgs::Image::ConstPtr img;
    {
      std::lock_guard<std::mutex> lock(mutex_);  // rosbag::Bag is not thread-safe
      try {
        rosbag::View view(bag_, rosbag::TopicQuery(topics_.depth), f.record_time, f.record_time);
        int rank = 0;
        for (const auto& m : view)
          if (rank++ == f.same_time_rank) {
            img = m.instantiate<sensor_msgs::Image>();
            break;
          }
      } catch (const rosbag::BagException& e) {
        throwDataError(where, "", std::string("corrupt bag: ") + e.what());
      }
    }
    if (!img) throwDataError(where, "", "message vanished from the bag");
    sensor_msgs::Image::ConstPtr colour;
    if (f.colour >= 0) {
      const MessageRef& c = colour_refs_[static_cast<size_t>(f.colour)];
      std::lock_guard<std::mutex> lock(mutex_);
      try {
        rosbag::View view(bag_, rosbag::TopicQuery(topics_.colour), c.record_time, c.record_time);
        int rank = 0;
        for (const auto& m : view)
          if (rank++ == c.same_time_rank) {
            colour = m.instantiate<sensor_msgs::Image>();
            break;
          }
      } catch (const rosbag::BagException& e) {
        throwDataError(where, topics_.colour, std::string("corrupt bag: ") + e.what());
      }
      if (!colour) throwDataError(where, topics_.colour, "colour message vanished from the bag");
    }
    DepthFrame out;
    out.index = static_cast<int>(i);
    out.timestamp_s = f.stamp_s;
    out.depth = toDepth(*img, k_.depth_unit_m, where);
    if (out.depth.width() != k_.width || out.depth.height() != k_.height)
      throwDataError(where, "size",
                     fmt::format("{}x{} differs from camera_info {}x{}", out.depth.width(), out.depth.height(),
                                 k_.width, k_.height));
    out.T_W_C = f.T_W_C;
    out.source = where;
    if (colour)
      out.colour = toColour(*colour, path_ + ": " + topics_.colour + " @" +
                                         fmt::format("{:.6f}", colour_refs_[static_cast<size_t>(f.colour)].stamp_s));
    return out;
  }

 private:
  void load(const DatasetSpec& spec) {
    topics_ = findTopics(bag_, spec);
    // Intrinsics from the first CameraInfo (pinhole K; distortion is not applied).
    {
      rosbag::View v(bag_, rosbag::TopicQuery(topics_.info));
      for (const auto& m : v) {
        auto info = m.instantiate<sensor_msgs::CameraInfo>();
        if (!info) continue;
        k_.width = static_cast<int>(info->width);
        k_.height = static_cast<int>(info->height);
        k_.fx = info->K[0], k_.fy = info->K[4], k_.cx = info->K[2], k_.cy = info->K[5];
        break;
      }
      if (k_.width == 0) throwDataError(path_, topics_.info, "no CameraInfo message");
    }
    k_.depth_unit_m = 0.001;
    std::string unit_source = "default";
    if (!topics_.unit.empty()) {
      rosbag::View v(bag_, rosbag::TopicQuery(topics_.unit));
      for (const auto& m : v)
        if (auto f = m.instantiate<std_msgs::Float32>()) {
          k_.depth_unit_m =
              std::stod(fmt::format("{}", f->data));  // shortest decimal of the float32: 0.001, not 0.0010000000475
          unit_source = topics_.unit;
          break;
        }
    }
    if (spec.has("depth_unit_m")) k_.depth_unit_m = spec.getDouble("depth_unit_m", 0.001), unit_source = "spec";
    if (!(k_.depth_unit_m > 0)) throwDataError(path_, unit_source, "depth unit must be positive [m]");
    k_.validate(path_ + ": " + topics_.info);

    std::vector<TimedPose> poses;
    const bool with_poses = spec.has("poses");
    const double tol = spec.getDouble("pose_tolerance_s", 0.02);
    if (!(tol >= 0)) throwUsageError("bag: pose_tolerance_s", "must be >= 0 [s]");
    const std::string pose_format = spec.get("pose_format", "auto");
    if (pose_format != "auto" && pose_format != "joints")
      throwUsageError("bag: pose_format", "'" + pose_format + "' (expected auto (4x4 or quaternion rows) or joints)");
    if (!with_poses && (pose_format == "joints" || spec.has("robot") || spec.has("handeye")))
      throwUsageError("bag: poses", "pose_format, robot and handeye need a poses=FILE");
    if (pose_format != "joints" && (spec.has("robot") || spec.has("handeye")))
      throwUsageError("bag: pose_format", "robot and handeye are used with pose_format=joints only");
    if (with_poses)
      poses = pose_format == "joints" ? resolveJointPoses(spec.get("poses"), spec) : readTimedPoses(spec.get("poses"));
    loadColour(spec);
    size_t messages = 0, without_pose = 0;
    std::string first_missing;
    rosbag::View v(bag_, rosbag::TopicQuery(topics_.depth));
    ros::Time prev;
    int rank = 0;
    for (const auto& m : v) {
      auto img = m.instantiate<sensor_msgs::Image>();
      if (!img) throwDataError(path_, topics_.depth, "message is not a sensor_msgs/Image");
      rank = (messages > 0 && m.getTime() == prev) ? rank + 1 : 0;
      prev = m.getTime();
      ++messages;
      FrameRef f{m.getTime(), rank, stampOf(*img, m), Transform::Identity()};
      if (with_poses) {
        const long p = nearestPose(poses, f.stamp_s, tol);
        if (p < 0) {
          if (without_pose++ == 0) first_missing = fmt::format("{:.6f}", f.stamp_s);
          continue;
        }
        f.T_W_C = poses[static_cast<size_t>(p)].T_W_C;
      }
      f.colour = nearestColour(f.stamp_s);
      frames_.push_back(f);
    }
    // No depth frame met a pose: a clock or file mismatch, named as such (not as an empty
    // frame range later).
    if (with_poses && messages > 0 && frames_.empty() && !poses.empty())
      throwDataError(path_, "poses",
                     fmt::format("none of the {} depth frames (first at t = {} s) has a pose in {} within {} s "
                                 "(poses from t = {:.6f} to {:.6f} s): are both on the same clock?",
                                 messages, first_missing, spec.get("poses"), tol, poses.front().t_s, poses.back().t_s));
    if (without_pose > 0)
      spdlog::warn("{}: {} of {} depth frames have no pose within {} s (first at t = {} s); skipped", path_,
                   without_pose, messages, tol, first_missing);
    meta_.spec = spec.text;
    meta_.kind = "bag";
    meta_.name = path_;
    meta_.sensor = topics_.unit.empty() ? "" : "d435";
    meta_.extra["depth_topic"] = topics_.depth;
    meta_.extra["info_topic"] = topics_.info;
    meta_.extra["depth_unit_source"] = unit_source;
    meta_.extra["depth_messages"] = std::to_string(messages);
    meta_.extra["frames_without_pose"] = std::to_string(without_pose);
    meta_.extra["poses"] = with_poses ? spec.get("poses") : "none (identity)";
    if (with_poses) meta_.extra["pose_format"] = pose_format;
    if (!topics_.colour.empty()) {
      size_t with_colour = 0;
      for (const auto& f : frames_) with_colour += f.colour >= 0 ? 1 : 0;
      meta_.extra["colour_topic"] = topics_.colour;
      meta_.extra["colour_messages"] = std::to_string(colour_refs_.size());
      meta_.extra["frames_with_colour"] = std::to_string(with_colour);
      if (colour_k_.width > 0)
        meta_.extra["colour_intrinsics"] =
            fmt::format("{}x{} fx {} fy {} cx {} cy {}", colour_k_.width, colour_k_.height, colour_k_.fx, colour_k_.fy,
                        colour_k_.cx, colour_k_.cy);
    }
    loadExtrinsics();
    std::string topics;
    for (const auto& t : listTopics())
      topics += (topics.empty() ? "" : "; ") + fmt::format("{} ({}, {})", t.topic, t.datatype, t.messages);
    meta_.extra["topics"] = topics;
  }

  /// Indexes the colour messages (stamps) so frames can pick the nearest; an encoding other
  /// than rgb8 / bgr8 disables colour with a warning (depth stays usable).
  void loadColour(const DatasetSpec& spec) {
    colour_tol_ = spec.getDouble("colour_tolerance_s", 0.01);
    if (!(colour_tol_ >= 0)) throwUsageError("bag: colour_tolerance_s", "must be >= 0 [s]");
    if (topics_.colour.empty()) return;
    rosbag::View v(bag_, rosbag::TopicQuery(topics_.colour));
    ros::Time prev;
    int rank = 0;
    for (const auto& m : v) {
      auto img = m.instantiate<sensor_msgs::Image>();
      if (!img) throwDataError(path_, topics_.colour, "message is not a sensor_msgs/Image");
      if (colour_refs_.empty() && img->encoding != "rgb8" && img->encoding != "bgr8") {
        spdlog::warn("{}: {}: encoding '{}' is not rgb8 / bgr8; frames get no colour", path_, topics_.colour,
                     img->encoding);
        topics_.colour.clear();
        return;
      }
      rank = (!colour_refs_.empty() && m.getTime() == prev) ? rank + 1 : 0;
      prev = m.getTime();
      colour_refs_.push_back({m.getTime(), rank, stampOf(*img, m)});
    }
    std::vector<size_t> order(colour_refs_.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    colour_by_time_ = order;
    std::stable_sort(colour_by_time_.begin(), colour_by_time_.end(),
                     [&](size_t a, size_t b) { return colour_refs_[a].stamp_s < colour_refs_[b].stamp_s; });
    if (!topics_.colour_info.empty()) {
      rosbag::View iv(bag_, rosbag::TopicQuery(topics_.colour_info));
      for (const auto& m : iv)
        if (auto info = m.instantiate<sensor_msgs::CameraInfo>()) {
          colour_k_.width = static_cast<int>(info->width);
          colour_k_.height = static_cast<int>(info->height);
          colour_k_.fx = info->K[0], colour_k_.fy = info->K[4], colour_k_.cx = info->K[2], colour_k_.cy = info->K[5];
          break;
        }
    }
  }

  long nearestColour(double t) const {
    long best = -1;
    double best_d = colour_tol_;
    const auto it = std::lower_bound(colour_by_time_.begin(), colour_by_time_.end(), t,
                                     [&](size_t i, double x) { return colour_refs_[i].stamp_s < x; });
    for (auto c : {it, it == colour_by_time_.begin() ? colour_by_time_.end() : std::prev(it)}) {
      if (c == colour_by_time_.end()) continue;
      const double d = std::abs(colour_refs_[*c].stamp_s - t);
      if (d <= best_d) best_d = d, best = static_cast<long>(*c);
    }
    return best;
  }

  /// The streams' tf/0 (pose in the reference stream) and from them T_colour_depth.
  void loadExtrinsics() {
    const auto first = [&](const std::string& topic) -> std::optional<Transform> {
      if (topic.empty()) return std::nullopt;
      rosbag::View v(bag_, rosbag::TopicQuery(topic));
      for (const auto& m : v)
        if (auto t = m.instantiate<geometry_msgs::Transform>()) return fromRosTransform(*t, path_ + ": " + topic);
      return std::nullopt;
    };
    const std::optional<Transform> depth = first(topics_.depth_tf), colour = first(topics_.colour_tf);
    if (depth) meta_.extra["depth_tf"] = describeTransform(*depth) + " (" + topics_.depth_tf + ")";
    if (colour) meta_.extra["colour_tf"] = describeTransform(*colour) + " (" + topics_.colour_tf + ")";
    if (colour) {
      // Both are poses in the reference stream; a missing depth tf means depth is the reference.
      const Transform T_ref_depth = depth ? *depth : Transform::Identity();
      depth_to_colour_ = colour->inverse() * T_ref_depth;
      meta_.extra["depth_to_colour"] = describeTransform(*depth_to_colour_) + " (p_colour = T p_depth)";
    }
  }

  std::vector<BagTopic> listTopics() const {
    std::map<std::string, BagTopic> by;
    rosbag::View all(bag_);
    for (const auto* c : all.getConnections()) by[c->topic] = {c->topic, c->datatype, 0};
    for (auto& [name, t] : by) t.messages = rosbag::View(bag_, rosbag::TopicQuery(name)).size();
    std::vector<BagTopic> out;
    for (auto& [name, t] : by) out.push_back(t);
    return out;
  }

  std::string path_;
  mutable rosbag::Bag bag_;
  mutable std::mutex mutex_;
  Topics topics_;
  Intrinsics k_;
  SequenceMetadata meta_;
  Scene scene_;
  std::vector<FrameRef> frames_;
  std::vector<MessageRef> colour_refs_;
  std::vector<size_t> colour_by_time_;  ///< colour_refs_ indices sorted by stamp
  double colour_tol_ = 0.01;
  Intrinsics colour_k_;
  std::optional<Transform> depth_to_colour_;
};

}  // namespace

std::unique_ptr<Sequence> openBagDataset(const DatasetSpec& spec) { return std::make_unique<BagSequence>(spec); }

std::vector<BagTopic> listBagTopics(const std::string& path) {
  rosbag::Bag bag;
  openBag(bag, path);
  std::map<std::string, BagTopic> by;
  try {
    rosbag::View all(bag);
    for (const auto* c : all.getConnections()) by[c->topic] = {c->topic, c->datatype, 0};
    for (auto& [name, t] : by) t.messages = rosbag::View(bag, rosbag::TopicQuery(name)).size();
  } catch (const rosbag::BagException& e) {
    throwDataError(path, "", std::string("corrupt bag: ") + e.what());
  }
  std::vector<BagTopic> out;
  for (auto& [name, t] : by) out.push_back(t);
  return out;
}

void registerBagDatasetKind() {
  static std::once_flag once;
  std::call_once(once, [] { registerDatasetKind("bag", [](const DatasetSpec& s) { return openBagDataset(s); }); });
}

}  // namespace probgrasp::io
