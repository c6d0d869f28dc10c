// Figures: files of the asked size and format, with the state colours where the states are.

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "plots/figures.h"
#include "plots/labels.h"
#include "plots/palette.h"
#include "plots/viewer_page.h"

namespace switchdyn {
namespace {

std::string temp_path(const std::string& name) {
  const std::string dir = std::string(SWITCHDYN_TEST_TMP) + "/viz_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

uint32_t big_endian(const std::string& b, size_t at) {
  return (uint32_t(uint8_t(b[at])) << 24) | (uint32_t(uint8_t(b[at + 1])) << 16) | (uint32_t(uint8_t(b[at + 2])) << 8) |
         uint32_t(uint8_t(b[at + 3]));
}

// A decoded 8-bit RGB(A) PNG, enough for cairo's output (no interlace).
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> pixels;
  Rgb at(int x, int y) const {
    const uint8_t* p = &pixels[(static_cast<size_t>(y) * width + x) * channels];
    return {p[0] / 255.0, p[1] / 255.0, p[2] / 255.0};
  }
};

Image decode_png(const std::string& path) {
  const std::string b = read_bytes(path);
  Image image;
  EXPECT_EQ(b.substr(1, 3), "PNG");
  std::string idat;
  int colour_type = 0;
  for (size_t at = 8; at + 8 <= b.size();) {
    const uint32_t length = big_endian(b, at);
    const std::string type = b.substr(at + 4, 4);
    if (type == "IHDR") {
      image.width = static_cast<int>(big_endian(b, at + 8));
      image.height = static_cast<int>(big_endian(b, at + 12));
      colour_type = uint8_t(b[at + 17]);
    } else if (type == "IDAT") {
      idat += b.substr(at + 8, length);
    }
    at += 12 + length;
  }
  image.channels = colour_type == 6 ? 4 : 3;
  const size_t stride = static_cast<size_t>(image.width) * image.channels;
  std::vector<uint8_t> raw((stride + 1) * image.height);
  uLongf size = raw.size();
  EXPECT_EQ(uncompress(raw.data(), &size, reinterpret_cast<const Bytef*>(idat.data()), idat.size()), Z_OK);
  image.pixels.resize(stride * image.height);
  for (int y = 0; y < image.height; ++y) {
    const uint8_t filter = raw[y * (stride + 1)];
    const uint8_t* in = &raw[y * (stride + 1) + 1];
    uint8_t* out = &image.pixels[y * stride];
    const uint8_t* up = y ? &image.pixels[(y - 1) * stride] : nullptr;
    for (size_t i = 0; i < stride; ++i) {
      const int a = i >= size_t(image.channels) ? out[i - image.channels] : 0, u = up ? up[i] : 0,
                c = (up && i >= size_t(image.channels)) ? up[i - image.channels] : 0;
      int v = in[i];
      if (filter == 1) v += a;
      else if (filter == 2) v += u;
      else if (filter == 3) v += (a + u) / 2;
      else if (filter == 4) {
        const int p = a + u - c, pa = std::abs(p - a), pb = std::abs(p - u), pc = std::abs(p - c);
        v += (pa <= pb && pa <= pc) ? a : pb <= pc ? u : c;
      }
      out[i] = static_cast<uint8_t>(v);
    }
  }
  return image;
}

bool near(const Rgb& a, const Rgb& b, double tolerance = 3.0 / 255) {
  return std::fabs(a.r - b.r) <= tolerance && std::fabs(a.g - b.g) <= tolerance && std::fabs(a.b - b.b) <= tolerance;
}

long count_colour(const Image& image, const Rgb& colour, double tolerance = 3.0 / 255) {
  long n = 0;
  for (int y = 0; y < image.height; ++y) for (int x = 0; x < image.width; ++x) n += near(image.at(x, y), colour, tolerance);
  return n;
}

TEST(Figures, SegmentationStripsAreTheStateColoursInTimeOrder) {
  SegmentationFigure figure;
  figure.width = 800;
  std::vector<int> states(100, 0);
  for (int t = 50; t < 100; ++t) states[t] = 1;
  figure.strips.push_back({"walk", states, {}});
  figure.strips.push_back({"run", std::vector<int>(60, 2), std::vector<std::string>(60, "running")});
  const std::string path = temp_path("segmentation.png");
  draw_segmentation(figure, path);
  const Image image = decode_png(path);
  EXPECT_EQ(image.width, 800);
  EXPECT_GT(image.height, 150);
  // Along the first strip's row: state 0 then state 1, switching near the middle of the axis.
  int row = -1;
  for (int y = 0; y < image.height && row < 0; ++y) {
    if (near(image.at(image.width / 3, y), state_colour(0))) row = y;
  }
  ASSERT_GE(row, 0) << "no state-0 colour in the figure";
  int first_one = -1, last_zero = -1;
  for (int x = 0; x < image.width; ++x) {
    if (near(image.at(x, row), state_colour(0))) last_zero = x;
    if (first_one < 0 && near(image.at(x, row), state_colour(1))) first_one = x;
  }
  ASSERT_GT(first_one, 0);
  EXPECT_LT(last_zero, first_one + 2);
  EXPECT_NEAR(first_one, image.width / 2, image.width / 8);
  EXPECT_GT(count_colour(image, state_colour(2)), 1000);  // the second strip
}

TEST(Figures, SvgOutputIsAnSvgDocument) {
  FitHistory h;
  for (int r = 1; r <= 20; ++r) {
    h.round.push_back(r);
    h.reconstruction.push_back(-100.0 / r);
    h.categorical_kl.push_back(5.0 / r);
    h.gaussian_kl.push_back(10.0 - r * 0.1);
    h.elbo.push_back(h.reconstruction.back() - h.categorical_kl.back() - h.gaussian_kl.back());
  }
  const std::string path = temp_path("elbo.svg");
  draw_fit_history(h, "fit", path);
  const std::string text = read_bytes(path);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("width=\"1000\""), std::string::npos);
  EXPECT_GT(text.size(), 5000u);
  const std::string png = temp_path("elbo.png");
  draw_fit_history(h, "fit", png);
  const Image image = decode_png(png);
  EXPECT_EQ(image.width, 1000);
  EXPECT_EQ(image.height, 640);
}

TEST(Figures, PredictionBandIsShadedAroundTheMean) {
  PredictionFigure figure;
  const int t = 120;
  ChannelTrace c{"x", Eigen::VectorXd(t), Eigen::VectorXd(t), Eigen::VectorXd::Constant(t, 0.3)};
  for (int i = 0; i < t; ++i) {
    c.truth[i] = std::sin(i * 0.1);
    c.mean[i] = std::sin(i * 0.1) + 0.05;
  }
  figure.channels = {c, c};
  figure.states = std::vector<int>(t, 1);
  const std::string path = temp_path("prediction.png");
  draw_prediction(figure, path);
  const Image image = decode_png(path);
  EXPECT_EQ(image.width, figure.width);
  EXPECT_GT(count_colour(image, predicted_colour(), 40.0 / 255), 500);  // the mean lines
  EXPECT_GT(count_colour(image, state_colour(1)), 1000);                // the state strip
  // The band: pale magenta (the prediction colour at 22% over white).
  const Rgb p = predicted_colour();
  const Rgb pale{1 - 0.22 * (1 - p.r), 1 - 0.22 * (1 - p.g), 1 - 0.22 * (1 - p.b)};
  EXPECT_GT(count_colour(image, pale, 6.0 / 255), 5000);
}

TEST(Figures, RejectsAnUnknownExtensionNamingThePath) {
  SegmentationFigure figure;
  figure.strips.push_back({"a", {0, 1}, {}});
  try {
    draw_segmentation(figure, temp_path("out.jpg"));
    FAIL() << "expected an InputError";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("out.jpg"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(".png or .svg"), std::string::npos);
  }
}

TEST(Labels, SegmentsInFramesAndSecondsBecomePerFrameLabels) {
  const std::string frames = temp_path("labels_frames.csv");
  std::ofstream(frames) << "start,end,label\n0,3,walk\n3,5,\"turn, left\"\n";
  const std::vector<std::string> a = read_frame_labels(frames, 6, 0);
  EXPECT_EQ(a, (std::vector<std::string>{"walk", "walk", "walk", "turn, left", "turn, left", ""}));
  const std::string seconds = temp_path("labels_seconds.csv");
  std::ofstream(seconds) << "start_s,end_s,label\n0.1,0.2,jump\n";
  const std::vector<std::string> b = read_frame_labels(seconds, 4, 10.0);
  EXPECT_EQ(b, (std::vector<std::string>{"", "jump", "", ""}));
  EXPECT_THROW(read_frame_labels(seconds, 4, 0.0), std::exception);  // seconds without a rate
}

TEST(Viewer, PageCarriesItsDataInlineAndNeedsNoNetwork) {
  Sequence s;
  s.columns = {"root_x", "root_y", "root_z", "knee_x", "knee_y", "knee_z"};
  s.joints = {"root", "knee"};
  s.joint_parent = {-1, 0};
  s.values = RowMatrix::Zero(3, 6);
  s.values(1, 4) = NAN;
  ViewerScene scene = scene_skeleton_from(s);
  EXPECT_EQ(scene.parents, (std::vector<int>{-1, 0}));
  scene.title = "a </script> title";
  scene.motions.push_back({"observed", "observed", viewer_points(s, s.columns, s.values, "s"), {0, 1, 1}});
  const std::string html = viewer_html(scene);
  EXPECT_EQ(html.find("</script> title"), std::string::npos);  // escaped inside the data
  EXPECT_NE(html.find("null"), std::string::npos);              // the missing value
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);               // no external script or image
  EXPECT_NE(html.find(state_colour(1).hex()), std::string::npos);
}

TEST(Viewer, ImageKeypointsAreNamedByPartAndDrawnUpright) {
  Sequence s;
  s.columns = {"nose_x", "nose_y", "tail_x", "tail_y"};
  s.values = RowMatrix::Zero(2, 4);
  s.values << 10, 20, 30, 40, 11, 21, NAN, NAN;
  s.image_coordinates = true;  // pixels: y grows downwards
  const ViewerScene scene = scene_skeleton_from(s);
  EXPECT_TRUE(scene.planar);
  EXPECT_EQ(scene.joints, (std::vector<std::string>{"nose", "tail"}));
  const RowMatrix points = viewer_points(s, s.columns, s.values, "s");
  ASSERT_EQ(points.cols(), 6);
  EXPECT_EQ(points(0, 0), 10);
  EXPECT_EQ(points(0, 1), -20);  // drawn with y up
  EXPECT_EQ(points(0, 2), 0);
  EXPECT_TRUE(std::isnan(points(1, 4)));
  s.image_coordinates = false;  // other 2-D data (the pendulum's x, y) as it is
  EXPECT_EQ(viewer_points(s, s.columns, s.values, "s")(0, 1), 20);
}

}  // namespace
}  // namespace switchdyn
