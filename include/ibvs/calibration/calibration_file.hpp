// Camera calibration files that robot builders already have, read with yaml-cpp (link it:
// `target_link_libraries(... yaml-cpp)`; the rest of ibvs does not need it):
// - OpenCV's cv::FileStorage YAML, as its calibration sample and tutorial write it:
//   image_width, image_height, camera_matrix and distortion_coefficients (!!opencv-matrix), and
//   fisheye_model: 1 when the coefficients are cv::fisheye's k1 … k4;
// - ROS's camera_info YAML (camera_calibration_parsers): image_width, image_height,
//   camera_matrix, distortion_model (plumb_bob, rational_polynomial, equidistant),
//   distortion_coefficients and projection_matrix.
// The result is the pinhole of eq 45 for the raw image and its lens model (lens_distortion.hpp).
// Start-up code: it allocates and may use exceptions inside, but every failure comes back as a
// named error with the field it is about.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ibvs/camera.hpp"
#include "ibvs/lens_distortion.hpp"
#include "ibvs/nodiscard.hpp"
#include "ibvs/number_text.hpp"
#include "ibvs/text_file.hpp"

namespace ibvs::calibration {

enum class IBVS_NODISCARD_ENUM CalibrationError : std::uint8_t {
  ok,
  unreadable_file,           ///< cannot be opened or read
  not_yaml,                  ///< not a YAML mapping
  unknown_format,            ///< neither OpenCV's nor ROS's fields
  missing_field,             ///< a field the format requires is absent
  bad_field,                 ///< a field of the wrong shape, type or value
  non_positive_focal,        ///< fx or fy ≤ 0
  unknown_model,             ///< a distortion model ibvs does not know
  unsupported_coefficients,  ///< non-zero coefficients of a model ibvs does not implement
  size_mismatch,             ///< the calibrated image size is not the camera's
};

constexpr const char* to_string(CalibrationError e) {
  switch (e) {
    case CalibrationError::ok: return "ok";
    case CalibrationError::unreadable_file: return "unreadable_file";
    case CalibrationError::not_yaml: return "not_yaml";
    case CalibrationError::unknown_format: return "unknown_format";
    case CalibrationError::missing_field: return "missing_field";
    case CalibrationError::bad_field: return "bad_field";
    case CalibrationError::non_positive_focal: return "non_positive_focal";
    case CalibrationError::unknown_model: return "unknown_model";
    case CalibrationError::unsupported_coefficients: return "unsupported_coefficients";
    case CalibrationError::size_mismatch: return "size_mismatch";
  }
  return "unknown";
}

enum class CalibrationFormat : std::uint8_t { opencv, ros };

constexpr const char* to_string(CalibrationFormat f) {
  return f == CalibrationFormat::opencv ? "opencv" : "ros";
}

struct CameraCalibration {
  Intrinsics<double> intrinsics{};
  LensDistortion<double> lens{};
  int width = 0;  ///< the image size the calibration was made at [pixel]
  int height = 0;
  CalibrationFormat format = CalibrationFormat::opencv;
};

struct [[nodiscard]] CalibrationResult {
  CameraCalibration calibration{};
  CalibrationError error = CalibrationError::ok;
  std::string field;    ///< the field the error is about (empty when ok)
  std::string message;  ///< what is wrong with it, with the values
  bool ok() const { return error == CalibrationError::ok; }
};

namespace detail {

inline CalibrationResult calibration_failure(CalibrationError e, std::string field,
                                             std::string message) {
  CalibrationResult r;
  r.error = e;
  r.field = std::move(field);
  r.message = std::move(message);
  return r;
}

/// A matrix field { rows, cols, data } of either format, as its values in row-major order.
/// Empty `error` when it was read.
struct MatrixField {
  std::vector<double> data;
  int rows = 0, cols = 0;
  CalibrationResult error;
};

/// `want_rows` × `want_cols` when they are given (> 0).
inline MatrixField read_matrix(const YAML::Node& root, const std::string& name, int want_rows = 0,
                               int want_cols = 0) {
  MatrixField m;
  const YAML::Node node = root[name];
  if (!node) {
    m.error = calibration_failure(CalibrationError::missing_field, name, "is missing");
    return m;
  }
  const YAML::Node rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!node.IsMap() || !rows || !cols || !data || !data.IsSequence()) {
    m.error = calibration_failure(CalibrationError::bad_field, name,
                                  "is not a matrix with rows, cols and a data list");
    return m;
  }
  try {
    m.rows = rows.as<int>();
    m.cols = cols.as<int>();
    for (const YAML::Node& v : data) m.data.push_back(v.as<double>());
  } catch (const YAML::Exception&) {
    m.error = calibration_failure(CalibrationError::bad_field, name,
                                  "has a size or a value that is not a number");
    return m;
  }
  if (m.rows < 1 || m.cols < 1 || m.rows > 16 || m.cols > 16 ||
      m.data.size() != std::size_t(m.rows) * std::size_t(m.cols)) {
    m.error = calibration_failure(CalibrationError::bad_field, name,
                                  "has " + std::to_string(m.data.size()) + " values for " +
                                      std::to_string(m.rows) + "x" + std::to_string(m.cols));
    return m;
  }
  if ((want_rows > 0 && m.rows != want_rows) || (want_cols > 0 && m.cols != want_cols)) {
    m.error = calibration_failure(CalibrationError::bad_field, name,
                                  "is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) +
                                      ", not " + std::to_string(want_rows) + "x" +
                                      std::to_string(want_cols));
    return m;
  }
  for (const double v : m.data)
    if (!std::isfinite(v)) {
      m.error = calibration_failure(CalibrationError::bad_field, name, "has a non-finite value");
      return m;
    }
  return m;
}

/// camera_matrix → Intrinsics: a 3×3 [fx 0 cx; 0 fy cy; 0 0 1] without skew.
inline CalibrationResult read_camera_matrix(const YAML::Node& root, CameraCalibration& c) {
  const MatrixField K = read_matrix(root, "camera_matrix", 3, 3);
  if (!K.error.ok()) return K.error;
  const std::vector<double>& k = K.data;
  if (!(k[0] > 0) || !(k[4] > 0))
    return calibration_failure(
        CalibrationError::non_positive_focal, "camera_matrix",
        "fx = " + real_text(k[0]) + " and fy = " + real_text(k[4]) + " must be > 0");
  if (k[1] != 0)
    return calibration_failure(CalibrationError::bad_field, "camera_matrix",
                               "has skew " + real_text(k[1]) + ": ibvs's pinhole has none");
  if (k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
    return calibration_failure(CalibrationError::bad_field, "camera_matrix",
                               "is not of the form [fx 0 cx; 0 fy cy; 0 0 1]");
  c.intrinsics = {k[0], k[4], k[2], k[5]};
  return {};
}

inline CalibrationResult read_size(const YAML::Node& root, const char* name, int& size) {
  const YAML::Node n = root[name];
  if (!n) return calibration_failure(CalibrationError::missing_field, name, "is missing");
  try {
    size = n.as<int>();
  } catch (const YAML::Exception&) {
    return calibration_failure(CalibrationError::bad_field, name, "is not an integer");
  }
  if (size < 1 || size > 65535)
    return calibration_failure(CalibrationError::bad_field, name,
                               "= " + std::to_string(size) + " is not a size in 1..65535");
  return {};
}

/// The coefficients beyond `used` (the rational model's k4 … k6, thin prism, tilt) must be zero.
inline CalibrationResult check_unused(const std::vector<double>& d, std::size_t used,
                                      const std::string& what) {
  for (std::size_t i = used; i < d.size(); ++i)
    if (d[i] != 0)
      return calibration_failure(CalibrationError::unsupported_coefficients,
                                 "distortion_coefficients",
                                 "coefficient " + std::to_string(i + 1) + " = " + real_text(d[i]) +
                                     ": " + what + " is not supported");
  return {};
}

/// Brown–Conrady from OpenCV's order k1, k2, p1, p2[, k3[, k4 … ]].
inline CalibrationResult brown_conrady(const std::vector<double>& d, CameraCalibration& c) {
  if (d.size() != 4 && d.size() != 5 && d.size() != 8 && d.size() != 12 && d.size() != 14)
    return calibration_failure(
        CalibrationError::bad_field, "distortion_coefficients",
        "has " + std::to_string(d.size()) + " values; Brown-Conrady takes 4, 5, 8, 12 or 14");
  if (CalibrationResult r = check_unused(d, 5, "the rational, thin-prism or tilted model"); !r.ok())
    return r;
  c.lens.model = DistortionModel::brown_conrady;
  for (std::size_t i = 0; i < 5; ++i) c.lens.k[i] = i < d.size() ? d[i] : 0.0;
  return {};
}

inline CalibrationResult equidistant(const std::vector<double>& d, CameraCalibration& c) {
  if (d.size() != 4)
    return calibration_failure(
        CalibrationError::bad_field, "distortion_coefficients",
        "has " + std::to_string(d.size()) + " values; the equidistant (fisheye) model takes 4");
  c.lens.model = DistortionModel::equidistant;
  c.lens.k = {d[0], d[1], d[2], d[3], 0.0};
  return {};
}

inline CalibrationResult read_opencv(const YAML::Node& root, CameraCalibration& c) {
  c.format = CalibrationFormat::opencv;
  const MatrixField D = read_matrix(root, "distortion_coefficients");
  if (!D.error.ok()) return D.error;
  if (D.rows != 1 && D.cols != 1)
    return calibration_failure(CalibrationError::bad_field, "distortion_coefficients",
                               "is not a vector");
  bool fisheye = false;
  if (const YAML::Node f = root["fisheye_model"]) {
    try {
      fisheye = f.as<int>() != 0;
    } catch (const YAML::Exception&) {
      return calibration_failure(CalibrationError::bad_field, "fisheye_model", "is not 0 or 1");
    }
  }
  return fisheye ? equidistant(D.data, c) : brown_conrady(D.data, c);
}

inline CalibrationResult read_ros(const YAML::Node& root, CameraCalibration& c) {
  c.format = CalibrationFormat::ros;
  std::string model;
  try {
    model = root["distortion_model"].as<std::string>();
  } catch (const YAML::Exception&) {
    return calibration_failure(CalibrationError::bad_field, "distortion_model", "is not a string");
  }
  const MatrixField D = read_matrix(root, "distortion_coefficients");
  if (!D.error.ok()) return D.error;
  if (root["projection_matrix"]) {
    const MatrixField p = read_matrix(root, "projection_matrix", 3, 4);
    if (!p.error.ok()) return p.error;
    if (!(p.data[0] > 0) || !(p.data[5] > 0))
      return calibration_failure(
          CalibrationError::non_positive_focal, "projection_matrix",
          "fx' = " + real_text(p.data[0]) + " and fy' = " + real_text(p.data[5]) + " must be > 0");
  }
  if (model == "plumb_bob" || model == "rational_polynomial") return brown_conrady(D.data, c);
  if (model == "equidistant") return equidistant(D.data, c);
  return calibration_failure(
      CalibrationError::unknown_model, "distortion_model",
      "'" + model + "' is not plumb_bob, rational_polynomial or equidistant");
}

}  // namespace detail

/// Reads a calibration from YAML text, in OpenCV's or ROS's format (told apart by ROS's
/// distortion_model field).
inline CalibrationResult parse_calibration(std::string_view yaml) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    return detail::calibration_failure(CalibrationError::not_yaml, "",
                                       "line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap())
    return detail::calibration_failure(CalibrationError::not_yaml, "", "is not a YAML mapping");
  if (!root["camera_matrix"])
    return detail::calibration_failure(CalibrationError::unknown_format, "camera_matrix",
                                       "is missing: not an OpenCV or ROS camera calibration");
  CalibrationResult r;
  if (CalibrationResult e = detail::read_size(root, "image_width", r.calibration.width); !e.ok())
    return e;
  if (CalibrationResult e = detail::read_size(root, "image_height", r.calibration.height); !e.ok())
    return e;
  if (CalibrationResult e = detail::read_camera_matrix(root, r.calibration); !e.ok()) return e;
  CalibrationResult e = root["distortion_model"] ? detail::read_ros(root, r.calibration)
                                                 : detail::read_opencv(root, r.calibration);
  if (!e.ok()) return e;
  return r;
}

/// Reads a calibration file: a regular file of at most 1 MiB (text_file.hpp).
inline CalibrationResult read_calibration(const std::string& path) {
  const TextFile file = read_text_file(path);
  if (!file.ok())
    return detail::calibration_failure(CalibrationError::unreadable_file, "", file.error);
  return parse_calibration(file.text);
}

/// size_mismatch unless the calibration was made at the camera's image size.
inline CalibrationResult check_image_size(const CameraCalibration& c, int width, int height) {
  if (c.width == width && c.height == height) {
    CalibrationResult r;
    r.calibration = c;
    return r;
  }
  return detail::calibration_failure(CalibrationError::size_mismatch, "image_width",
                                     "the calibration is for " + std::to_string(c.width) + "x" +
                                         std::to_string(c.height) + ", the camera gives " +
                                         std::to_string(width) + "x" + std::to_string(height));
}

}  // namespace ibvs::calibration
