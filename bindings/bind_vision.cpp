// Bindings of cpp/vision/: the board extractor, the camera optics, the screen localizer and the few
// image utilities Python needs (numpy in, numpy out; Python does not import cv2). Images are HxWx3
// (BGR unless a `channels` argument says "rgb") or HxW uint8 arrays.
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>

#include "common.h"
#include "vision/board_extractor.h"
#include "vision/image_ops.h"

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
};

PyExtraction to_python(const baxter::vision::Extraction& e, int tile_size) {
  PyExtraction p;
  p.found = e.found;
  p.reason = e.reason;
  p.candidates = e.candidates;
  p.low_contrast = e.low_contrast;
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

// The extractor behind a lock: calls release the GIL, and one extractor's buffers are not shared.
struct PyBoardExtractor {
  explicit PyBoardExtractor(const ExtractorOptions& o) : extractor(o) {}
  BoardExtractor extractor;
  std::mutex lock;
};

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
      .def_readwrite("normalise_clip", &ExtractorOptions::normalise_clip);

  py::class_<PyExtraction>(m, "Extraction", "Result of BoardExtractor.extract (copies)")
      .def_readonly("found", &PyExtraction::found)
      .def_readonly("reason", &PyExtraction::reason)
      .def_readonly("corners", &PyExtraction::corners)
      .def_readonly("tiles", &PyExtraction::tiles)
      .def_readonly("cells", &PyExtraction::cells)
      .def_readonly("candidates", &PyExtraction::candidates)
      .def_readonly("low_contrast", &PyExtraction::low_contrast)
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
