// Bindings of cpp/vision/: the board extractor, the camera optics, the screen localizer and the few
// image utilities Python needs (numpy in, numpy out; Python does not import cv2). Images are HxWx3
// (BGR unless a `channels` argument says "rgb") or HxW uint8 arrays.
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>

#include "common.h"
#include "vision/board_extractor.h"
#include "vision/camera_optics.h"
#include "vision/image_ops.h"
#include "vision/screen_localizer.h"

namespace {

using baxter::vision::BoardExtractor;
using baxter::vision::Channels;
using baxter::vision::ExtractorOptions;
using baxter::vision::Quad;

// A numpy image as a cv::Mat header over the same memory (no copy). Keeps `arr` alive via caller.
cv::Mat as_mat(const py::array& arr, const char* what, bool colour_only) {
  if (!py::isinstance<py::array_t<uint8_t>>(arr) || arr.dtype().kind() != 'u' || arr.itemsize() != 1)
    throw std::invalid_argument(std::string(what) + ": the image must be a uint8 array, got dtype " +
                                std::string(py::str(arr.dtype())));
  const bool c_contig = (arr.flags() & py::array::c_style) != 0;
  if (!c_contig)
    throw std::invalid_argument(std::string(what) + ": the image must be C-contiguous (np.ascontiguousarray)");
  if (arr.ndim() == 3 && arr.shape(2) == 3)
    return cv::Mat(static_cast<int>(arr.shape(0)), static_cast<int>(arr.shape(1)), CV_8UC3,
                   const_cast<void*>(arr.data()));
  if (!colour_only && arr.ndim() == 2)
    return cv::Mat(static_cast<int>(arr.shape(0)), static_cast<int>(arr.shape(1)), CV_8UC1,
                   const_cast<void*>(arr.data()));
  throw std::invalid_argument(std::string(what) + (colour_only ? ": the image must be HxWx3 (BGR)"
                                                               : ": the image must be HxWx3 (BGR) or HxW"));
}

py::array_t<uint8_t> to_numpy(const cv::Mat& m) {
  CV_Assert(m.depth() == CV_8U && m.isContinuous());
  std::vector<py::ssize_t> shape = {m.rows, m.cols};
  if (m.channels() > 1) shape.push_back(m.channels());
  py::array_t<uint8_t> out(shape);
  std::memcpy(out.mutable_data(), m.data, m.total() * m.elemSize());
  return out;
}

Quad as_quad(const py::array_t<double, py::array::c_style | py::array::forcecast>& pts, const char* what) {
  if (pts.ndim() != 2 || pts.shape(0) != 4 || pts.shape(1) != 2)
    throw std::invalid_argument(std::string(what) + ": expected a 4x2 array of (x, y) points");
  Quad q;
  for (int i = 0; i < 4; ++i) {
    const double x = pts.at(i, 0), y = pts.at(i, 1);
    if (!std::isfinite(x) || !std::isfinite(y))
      throw std::invalid_argument(std::string(what) + ": points must be finite");
    q[i] = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
  }
  return q;
}

// What Python gets back: copies, so the extractor's buffers can be reused by the next call.
struct PyExtraction {
  bool found;
  std::string reason;
  py::array_t<float> corners;  // 4x2 (x, y): TL, TR, BR, BL
  py::array_t<float> tiles;    // 16 x tile_size^2
  py::array_t<uint8_t> cells;  // 16 x tile_size x tile_size, before normalisation
  int candidates;
  bool low_contrast;
  bool near;
};

PyExtraction to_python(const baxter::vision::Extraction& e, int tile_size) {
  PyExtraction p;
  p.found = e.found;
  p.reason = e.reason;
  p.candidates = e.candidates;
  p.low_contrast = e.low_contrast;
  p.near = e.near;
  p.corners = py::array_t<float>({4, 2});
  auto c = p.corners.mutable_unchecked<2>();
  for (int i = 0; i < 4; ++i) {
    c(i, 0) = e.corners[i].x;
    c(i, 1) = e.corners[i].y;
  }
  p.tiles = py::array_t<float>({e.tiles.rows, e.tiles.cols});
  std::memcpy(p.tiles.mutable_data(), e.tiles.data, e.tiles.total() * sizeof(float));
  p.cells = py::array_t<uint8_t>({16, tile_size, tile_size});
  std::memcpy(p.cells.mutable_data(), e.cells.data, e.cells.total());
  return p;
}

cv::Matx33d as_matx33(const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* what) {
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw std::invalid_argument(std::string(what) + ": expected a 3x3 matrix");
  cv::Matx33d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      m(i, j) = a.at(i, j);
      if (!std::isfinite(m(i, j))) throw std::invalid_argument(std::string(what) + ": entries must be finite");
    }
  return m;
}

template <int R, int C>
py::array_t<double> matx_to_numpy(const cv::Matx<double, R, C>& m) {
  py::array_t<double> out({R, C});
  auto o = out.mutable_unchecked<2>();
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) o(i, j) = m(i, j);
  return out;
}

py::array_t<float> quad_to_numpy(const Quad& q) {
  py::array_t<float> out({4, 2});
  auto o = out.mutable_unchecked<2>();
  for (int i = 0; i < 4; ++i) o(i, 0) = q[i].x, o(i, 1) = q[i].y;
  return out;
}

struct PyLocalization {
  bool found;
  std::string reason;
  py::array_t<double> board_in_camera;  // 4x4
  double rms_px, max_px;
  py::array_t<float> corners;  // 4x2
};

PyLocalization to_python(const baxter::vision::Localization& l) {
  return {l.found, l.reason, matx_to_numpy(l.board_in_camera), l.rms_px, l.max_px, quad_to_numpy(l.corners)};
}

struct PyCameraOptics {
  PyCameraOptics(const cv::Matx33d& k, cv::Size size) : optics(k, size) {}
  baxter::vision::CameraOptics optics;
  std::mutex lock;
};

struct PyScreenLocalizer {
  PyScreenLocalizer(double side, const cv::Matx33d& k, const std::vector<double>& d, double max_rms,
                    const ExtractorOptions& o)
      : localizer(side, k, d, max_rms, o) {}
  baxter::vision::ScreenLocalizer localizer;
  std::mutex lock;
};

// The extractor behind a lock: calls release the GIL, and one extractor's buffers are not shared.
struct PyBoardExtractor {
  explicit PyBoardExtractor(const ExtractorOptions& o) : extractor(o) {}
  BoardExtractor extractor;
  std::mutex lock;
};


void bind_optics(py::module_& m) {
  using baxter::vision::OpticsSettings;
  py::class_<OpticsSettings>(m, "OpticsSettings",
                             "What the true camera and the light do to a pinhole render (all ideal by default)")
      .def(py::init<>())
      .def_readwrite("focal_scale", &OpticsSettings::focal_scale)
      .def_readwrite("cx_offset_px", &OpticsSettings::cx_offset_px)
      .def_readwrite("cy_offset_px", &OpticsSettings::cy_offset_px)
      .def_readwrite("k1", &OpticsSettings::k1)
      .def_readwrite("k2", &OpticsSettings::k2)
      .def_readwrite("intensity", &OpticsSettings::intensity)
      .def_readwrite("colour_temp_k", &OpticsSettings::colour_temp_k)
      .def_readwrite("glare", &OpticsSettings::glare)
      .def_readwrite("glare_x_px", &OpticsSettings::glare_x_px)
      .def_readwrite("glare_y_px", &OpticsSettings::glare_y_px)
      .def_readwrite("glare_sigma_px", &OpticsSettings::glare_sigma_px)
      .def_readwrite("blur_dx_px", &OpticsSettings::blur_dx_px)
      .def_readwrite("blur_dy_px", &OpticsSettings::blur_dy_px)
      .def_readwrite("auto_exposure", &OpticsSettings::auto_exposure)
      .def_readwrite("ae_target", &OpticsSettings::ae_target)
      .def_readwrite("ae_bias_ev", &OpticsSettings::ae_bias_ev)
      .def_readwrite("shot_noise", &OpticsSettings::shot_noise)
      .def_readwrite("read_noise", &OpticsSettings::read_noise)
      .def_readwrite("seed", &OpticsSettings::seed);
  m.def(
      "planckian_tint",
      [](double kelvin) {
        const cv::Vec3d t = baxter::vision::planckian_tint(kelvin);
        return py::make_tuple(t[0], t[1], t[2]);
      },
      py::arg("kelvin"), "(r, g, b) linear gains of a light at `kelvin` for a camera balanced for 6500 K");
  py::class_<PyCameraOptics>(m, "CameraOptics",
                             "The camera's image of the world's pinhole render (vision/camera_optics.h)")
      .def(py::init([](const py::array_t<double, py::array::c_style | py::array::forcecast>& k, int width,
                       int height) {
             return std::make_unique<PyCameraOptics>(as_matx33(k, "CameraOptics k_render"), cv::Size(width, height));
           }),
           py::arg("k_render"), py::arg("width"), py::arg("height"))
      .def(
          "apply",
          [](PyCameraOptics& self, const py::array& image, const baxter::vision::OpticsSettings& settings,
             const std::string& channels) {
            const cv::Mat mat = as_mat(image, "CameraOptics.apply", true);
            const Channels order = baxter::vision::parse_channels(channels);
            py::array_t<uint8_t> out({mat.rows, mat.cols, 3});
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> guard(self.lock);
              const cv::Mat& r = self.optics.apply(mat, settings, order);
              std::memcpy(out.mutable_data(), r.data, r.total() * r.elemSize());
            }
            return out;
          },
          py::arg("image"), py::arg("settings"), py::arg("channels") = "rgb",
          "HxWx3 uint8 render (channel order `channels`; the world renders RGB) -> the camera's image")
      .def(
          "project",
          [](PyCameraOptics& self, const py::array_t<double, py::array::c_style | py::array::forcecast>& points,
             const baxter::vision::OpticsSettings& settings) {
            if (points.ndim() != 2 || points.shape(1) != 2)
              throw std::invalid_argument("CameraOptics.project: points must be N x 2");
            py::array_t<double> out({points.shape(0), py::ssize_t(2)});
            auto o = out.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < points.shape(0); ++i) {
              const cv::Point2d p = self.optics.project({points.at(i, 0), points.at(i, 1)}, settings);
              o(i, 0) = p.x, o(i, 1) = p.y;
            }
            return out;
          },
          py::arg("points"), py::arg("settings"), "N x 2 render pixels -> where the true camera sees them")
      .def(
          "true_intrinsics",
          [](PyCameraOptics& self, const baxter::vision::OpticsSettings& s) {
            return matx_to_numpy(self.optics.true_intrinsics(s));
          },
          py::arg("settings"))
      .def_property_readonly("last_gain", [](PyCameraOptics& self) { return self.optics.last_gain(); },
                             "The auto-exposure gain of the last apply");
}

void bind_localizer(py::module_& m) {
  py::class_<PyLocalization>(m, "Localization", "Result of ScreenLocalizer.locate (copies)")
      .def_readonly("found", &PyLocalization::found)
      .def_readonly("reason", &PyLocalization::reason)
      .def_readonly("board_in_camera", &PyLocalization::board_in_camera,
                    "4x4 T_camera_board (OpenCV camera frame: x right, y down, z forward; board frame: "
                    "origin at its centre on the glass, x right, y up the screen, z out of the glass)")
      .def_readonly("rms_px", &PyLocalization::rms_px)
      .def_readonly("max_px", &PyLocalization::max_px)
      .def_readonly("corners", &PyLocalization::corners)
      .def("__repr__", [](const PyLocalization& l) {
        return l.found ? "<Localization found, rms " + std::to_string(l.rms_px) + " px>"
                       : "<Localization not found: " + l.reason + ">";
      });
  py::class_<PyScreenLocalizer>(m, "ScreenLocalizer",
                                "The board's pose in the camera frame by PnP (vision/screen_localizer.h)")
      .def(py::init([](double side, const py::array_t<double, py::array::c_style | py::array::forcecast>& k,
                       const std::vector<double>& distortion, double max_rms_px, const ExtractorOptions& options) {
             return std::make_unique<PyScreenLocalizer>(side, as_matx33(k, "ScreenLocalizer k"), distortion,
                                                        max_rms_px, options);
           }),
           py::arg("board_side_m"), py::arg("k"), py::arg("distortion") = std::vector<double>{},
           py::arg("max_rms_px") = 1.5, py::arg("options") = ExtractorOptions{})
      .def(
          "locate",
          [](PyScreenLocalizer& self, const py::array& image, const std::string& channels) {
            const cv::Mat mat = as_mat(image, "ScreenLocalizer.locate", true);
            const Channels order = baxter::vision::parse_channels(channels);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> guard(self.lock);
            const auto& l = self.localizer.locate(mat, order);
            py::gil_scoped_acquire acquire;
            return to_python(l);
          },
          py::arg("image"), py::arg("channels") = "bgr", "Find the board in an HxWx3 uint8 image and locate it")
      .def(
          "locate_corners",
          [](PyScreenLocalizer& self, const py::array& corners) {
            const Quad q = as_quad(corners, "ScreenLocalizer.locate_corners corners");
            std::lock_guard<std::mutex> guard(self.lock);
            return to_python(self.localizer.locate_corners(q));
          },
          py::arg("corners"), "Locate a board whose image corners (4x2: TL, TR, BR, BL) are known")
      .def_property_readonly("intrinsics",
                             [](PyScreenLocalizer& self) { return matx_to_numpy(self.localizer.intrinsics()); });
}

}  // namespace

void bind_vision(py::module_& m) {
  // OpenCV single-threaded: each call here is a few milliseconds on small images, and handing work
  // to a thread pool on a busy 2-core machine costs more wall time than it saves.
  cv::setNumThreads(1);
  m.def("set_opencv_threads", [](int n) { cv::setNumThreads(n); }, py::arg("n"),
        "Threads OpenCV may use (the module sets 1 at import)");

  py::class_<ExtractorOptions>(m, "ExtractorOptions", "Tunable figures of BoardExtractor")
      .def(py::init<>())
      .def_readwrite("tile_size", &ExtractorOptions::tile_size)
      .def_readwrite("canonical_size", &ExtractorOptions::canonical_size)
      .def_readwrite("cell_margin", &ExtractorOptions::cell_margin)
      .def_readwrite("detect_max_side", &ExtractorOptions::detect_max_side)
      .def_readwrite("canny_low", &ExtractorOptions::canny_low)
      .def_readwrite("canny_high", &ExtractorOptions::canny_high)
      .def_readwrite("low_contrast_factor", &ExtractorOptions::low_contrast_factor)
      .def_readwrite("min_area_fraction", &ExtractorOptions::min_area_fraction)
      .def_readwrite("max_area_fraction", &ExtractorOptions::max_area_fraction)
      .def_readwrite("min_side_ratio", &ExtractorOptions::min_side_ratio)
      .def_readwrite("border_margin_px", &ExtractorOptions::border_margin_px)
      .def_readwrite("max_candidates", &ExtractorOptions::max_candidates)
      .def_readwrite("normalise_sigma", &ExtractorOptions::normalise_sigma)
      .def_readwrite("normalise_floor", &ExtractorOptions::normalise_floor)
      .def_readwrite("normalise_clip", &ExtractorOptions::normalise_clip)
      .def_readwrite("near_radius_px", &ExtractorOptions::near_radius_px)
      .def_readwrite("near_agreement_px", &ExtractorOptions::near_agreement_px);

  py::class_<PyExtraction>(m, "Extraction", "Result of BoardExtractor.extract (copies)")
      .def_readonly("found", &PyExtraction::found)
      .def_readonly("reason", &PyExtraction::reason)
      .def_readonly("corners", &PyExtraction::corners)
      .def_readonly("tiles", &PyExtraction::tiles)
      .def_readonly("cells", &PyExtraction::cells)
      .def_readonly("candidates", &PyExtraction::candidates)
      .def_readonly("low_contrast", &PyExtraction::low_contrast)
      .def_readonly("near", &PyExtraction::near)
      .def("__repr__", [](const PyExtraction& e) {
        return e.found ? std::string("<Extraction found>") : "<Extraction not found: " + e.reason + ">";
      });

  py::class_<PyBoardExtractor>(m, "BoardExtractor",
                               "Finds the 2048 board in a colour image and cuts 16 normalised tiles")
      .def(py::init<const ExtractorOptions&>(), py::arg("options") = ExtractorOptions{})
      .def_property_readonly("options", [](const PyBoardExtractor& self) { return self.extractor.options(); })
      .def_property_readonly("padding", [](const PyBoardExtractor& self) { return self.extractor.layout().padding; })
      .def(
          "extract",
          [](PyBoardExtractor& self, const py::array& image, const std::string& channels) {
            const cv::Mat mat = as_mat(image, "BoardExtractor.extract", true);
            const Channels order = baxter::vision::parse_channels(channels);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> guard(self.lock);
            const auto& e = self.extractor.extract(mat, order);
            py::gil_scoped_acquire acquire;
            return to_python(e, self.extractor.options().tile_size);
          },
          py::arg("image"), py::arg("channels") = "bgr",
          "Find the board in an HxWx3 uint8 image whose channels are in the order `channels` (\"bgr\" or "
          "\"rgb\"). Detection is the same for either order; the order only weighs the tiles' luminance")
      .def(
          "extract_near",
          [](PyBoardExtractor& self, const py::array& image, const py::array& expected, const std::string& channels) {
            const cv::Mat mat = as_mat(image, "BoardExtractor.extract_near", true);
            const Quad q = as_quad(expected, "BoardExtractor.extract_near expected");
            const Channels order = baxter::vision::parse_channels(channels);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> guard(self.lock);
            const auto& e = self.extractor.extract_near(mat, q, order);
            py::gil_scoped_acquire acquire;
            return to_python(e, self.extractor.options().tile_size);
          },
          py::arg("image"), py::arg("expected"), py::arg("channels") = "bgr",
          "extract() where the board is expected (4x2 corners: TL, TR, BR, BL): its outline refined and "
          "verified from there, else (or more than options.near_agreement_px away) the whole image searched; "
          "`near` on the result says which")
      .def(
          "extract_at",
          [](PyBoardExtractor& self, const py::array& image, const py::array& corners, const std::string& channels) {
            const cv::Mat mat = as_mat(image, "BoardExtractor.extract_at", true);
            const Quad q = as_quad(corners, "BoardExtractor.extract_at corners");
            const Channels order = baxter::vision::parse_channels(channels);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> guard(self.lock);
            const auto& e = self.extractor.extract_at(mat, q, order);
            py::gil_scoped_acquire acquire;
            return to_python(e, self.extractor.options().tile_size);
          },
          py::arg("image"), py::arg("corners"), py::arg("channels") = "bgr",
          "Tiles of a board with known corners (4x2: TL, TR, BR, BL), no detection");

  bind_optics(m);
  bind_localizer(m);

  m.def(
      "perspective_transform",
      [](const py::array& src, const py::array& dst) {
        const Quad s = as_quad(src, "perspective_transform src");
        const Quad d = as_quad(dst, "perspective_transform dst");
        const cv::Mat h = baxter::vision::perspective_transform(s, d);
        py::array_t<double> out({3, 3});
        std::memcpy(out.mutable_data(), h.ptr<double>(), 9 * sizeof(double));
        return out;
      },
      py::arg("src"), py::arg("dst"), "3x3 homography taking 4 points (4x2) to 4 points");
  m.def(
      "warp_perspective",
      [](const py::array& image, const py::array_t<double, py::array::c_style | py::array::forcecast>& h,
         int width, int height, std::vector<double> border) {
        const cv::Mat mat = as_mat(image, "warp_perspective", false);
        if (h.ndim() != 2 || h.shape(0) != 3 || h.shape(1) != 3)
          throw std::invalid_argument("warp_perspective: the homography must be 3x3");
        if (border.size() != 1 && border.size() != 3)
          throw std::invalid_argument("warp_perspective: border must have 1 or 3 values");
        cv::Mat hm(3, 3, CV_64F);
        std::memcpy(hm.ptr<double>(), h.data(), 9 * sizeof(double));
        const cv::Scalar b = border.size() == 3 ? cv::Scalar(border[0], border[1], border[2])
                                                : cv::Scalar::all(border[0]);
        cv::Mat out;
        {
          py::gil_scoped_release release;
          out = baxter::vision::warp_perspective(mat, hm, width, height, b);
        }
        return to_numpy(out);
      },
      py::arg("image"), py::arg("h"), py::arg("width"), py::arg("height"),
      py::arg("border") = std::vector<double>{0.0, 0.0, 0.0},
      "Warp by a 3x3 homography (image -> output pixels), bilinear, constant border");
  m.def(
      "gaussian_blur",
      [](const py::array& image, double sigma) {
        const cv::Mat mat = as_mat(image, "gaussian_blur", false);
        cv::Mat out;
        {
          py::gil_scoped_release release;
          out = baxter::vision::gaussian_blur(mat, sigma);
        }
        return to_numpy(out);
      },
      py::arg("image"), py::arg("sigma"));
  m.def(
      "resize",
      [](const py::array& image, int width, int height) {
        const cv::Mat mat = as_mat(image, "resize", false);
        cv::Mat out;
        {
          py::gil_scoped_release release;
          out = baxter::vision::resize_image(mat, width, height);
        }
        return to_numpy(out);
      },
      py::arg("image"), py::arg("width"), py::arg("height"));
  m.def(
      "load_bgr", [](const std::string& path) { return to_numpy(baxter::vision::load_bgr(path)); },
      py::arg("path"), "Read an image file as HxWx3 uint8 BGR");
}
