#include <gtest/gtest.h>

#include <vacgrasp/cloud_io/cloud_io.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"  // tests/runtime: TempDir

using namespace vacgrasp::cloud_io;
using vacgrasp::testing::TempDir;

namespace {

CloudFrame organized_frame(std::uint32_t w, std::uint32_t h) {
  CloudFrame f;
  f.width = w;
  f.height = h;
  for (std::uint32_t i = 0; i < w * h; ++i) {
    f.xyz.push_back(0.01f * i);
    f.xyz.push_back(-0.02f * i);
    f.xyz.push_back(i == 1 ? NAN : 0.5f + 0.001f * i);
  }
  return f;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const CloudFileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CloudIo, PcdRoundTripKeepsOrganizationAndNaN) {
  TempDir dir("cloud_io_pcd");
  const CloudFrame in = organized_frame(4, 3);
  save_pcd(dir.file("a.pcd"), in);
  const CloudFrame out = load_cloud_file(dir.file("a.pcd"));
  EXPECT_EQ(out.width, 4u);
  EXPECT_EQ(out.height, 3u);
  ASSERT_EQ(out.xyz.size(), in.xyz.size());
  EXPECT_TRUE(std::isnan(out.xyz[5]));
  EXPECT_FALSE(out.is_dense());
  EXPECT_FLOAT_EQ(out.xyz[3 * 7 + 2], in.xyz[3 * 7 + 2]);
}

TEST(CloudIo, AsciiPlyIsReadAsAnUnorganizedCloudWithColour) {
  TempDir dir("cloud_io_ply");
  std::ofstream(dir.file("a.ply")) << "ply\nformat ascii 1.0\nelement vertex 2\n"
                                      "property float x\nproperty float y\nproperty float z\n"
                                      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
                                      "0.1 0.2 0.9 255 0 0\n-0.1 0.0 1.1 0 255 0\n";
  const CloudFrame f = load_cloud_file(dir.file("a.ply"));
  EXPECT_EQ(f.width * f.height, 2u);
  ASSERT_EQ(f.xyz.size(), 6u);
  EXPECT_FLOAT_EQ(f.xyz[2], 0.9f);
  EXPECT_FLOAT_EQ(f.xyz[3], -0.1f);
  ASSERT_EQ(f.rgb.size(), 6u);
  EXPECT_EQ(f.rgb[0], 255);
  EXPECT_EQ(f.rgb[4], 255);
}

TEST(CloudIo, DepthPngIsBackProjectedWithTheIntrinsics) {
  TempDir dir("cloud_io_png");
  cv::Mat depth(4, 6, CV_16UC1, cv::Scalar(1000));  // 1.000 m everywhere
  depth.at<std::uint16_t>(2, 3) = 0;                  // invalid
  depth.at<std::uint16_t>(0, 0) = 800;
  cv::imwrite(dir.file("d.png"), depth);
  DepthImageOptions o;
  o.intrinsics = {500.0, 500.0, 2.5, 1.5};
  const CloudFrame f = load_cloud_file(dir.file("d.png"), o);
  EXPECT_EQ(f.width, 6u);
  EXPECT_EQ(f.height, 4u);
  EXPECT_NEAR(f.xyz[2], 0.8, 1e-6);
  EXPECT_NEAR(f.xyz[0], (0 - 2.5) * 0.8 / 500.0, 1e-6);
  EXPECT_NEAR(f.xyz[1], (0 - 1.5) * 0.8 / 500.0, 1e-6);
  EXPECT_TRUE(std::isnan(f.xyz[3 * (2 * 6 + 3) + 2]));
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 500.0);
}

TEST(CloudIo, DepthPngWithoutIntrinsicsIsRefused) {
  TempDir dir("cloud_io_png_k");
  cv::imwrite(dir.file("d.png"), cv::Mat(2, 2, CV_16UC1, cv::Scalar(1000)));
  EXPECT_NE(error_of([&] { load_cloud_file(dir.file("d.png")); }).find("needs camera intrinsics"), std::string::npos);
}

TEST(CloudIo, EightBitPngIsRefusedAsNotADepthImage) {
  TempDir dir("cloud_io_png8");
  cv::imwrite(dir.file("c.png"), cv::Mat(2, 2, CV_8UC3, cv::Scalar(1, 2, 3)));
  DepthImageOptions o;
  o.intrinsics = {500, 500, 1, 1};
  EXPECT_NE(error_of([&] { load_cloud_file(dir.file("c.png"), o); }).find("must be 16-bit single-channel"),
            std::string::npos);
}

TEST(CloudIo, FilesThatAreNotCloudsGiveAClearError) {
  TempDir dir("cloud_io_bad");
  dir.write("text.pcd", "this is not a point cloud\n");
  dir.write("notes.txt", "hello");
  EXPECT_NE(error_of([&] { load_cloud_file(dir.file("text.pcd")); }).find("text.pcd:1: not a valid pcd file"),
            std::string::npos);
  dir.write("points.pcd", "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\n"
                          "POINTS 4\nDATA ascii\n1 2 3\n");
  EXPECT_NE(error_of([&] { load_cloud_file(dir.file("points.pcd")); }).find("WIDTH x HEIGHT = 5 but POINTS = 4"),
            std::string::npos);
  dir.write("fake.ply", "not a ply\n");
  EXPECT_NE(error_of([&] { load_cloud_file(dir.file("fake.ply")); }).find("does not start with 'ply'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_cloud_file(dir.file("notes.txt")); }).find("unknown cloud file type '.txt'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_cloud_file(dir.file("missing.pcd")); }).find("missing.pcd: no such file"),
            std::string::npos);
}

TEST(CloudIo, FolderAndGlobExpandToSortedCloudFiles) {
  TempDir dir("cloud_io_glob");
  for (const char* n : {"b.pcd", "a.pcd", "c.ply"}) dir.write(n, "x");
  dir.write("readme.txt", "x");
  const auto all = expand_cloud_paths(dir.path().string());
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(std::filesystem::path(all[0]).filename(), "a.pcd");
  const auto pcd = expand_cloud_paths(dir.file("*.pcd"));
  EXPECT_EQ(pcd.size(), 2u);
  EXPECT_NE(error_of([&] { expand_cloud_paths(dir.file("*.png")); }).find("no .pcd, .ply or .png file matches"),
            std::string::npos);
}

TEST(CloudIo, IntrinsicsFileAcceptsNamedFieldsOrCameraMatrix) {
  TempDir dir("cloud_io_k");
  const auto a = load_intrinsics_file(dir.write("a.yaml", "fx: 525\nfy: 526\ncx: 319.5\ncy: 239.5\n"));
  EXPECT_DOUBLE_EQ(a.fy, 526);
  const auto b = load_intrinsics_file(dir.write("b.yaml", "K: [600, 0, 320, 0, 601, 240, 0, 0, 1]\n"));
  EXPECT_DOUBLE_EQ(b.fx, 600);
  EXPECT_DOUBLE_EQ(b.cy, 240);
  EXPECT_NE(error_of([&] { load_intrinsics_file(dir.write("c.yaml", "fx: 1\n")); }).find("need fx, fy, cx, cy"),
            std::string::npos);
}

}  // namespace

TEST(CloudIo, AColourImageBesideADepthPngGivesTheCloudItsRgb) {
  TempDir dir("cloud_io_colour");
  cv::imwrite(dir.file("f_000.png"), cv::Mat(2, 3, CV_16UC1, cv::Scalar(1000)));
  cv::Mat bgr(2, 3, CV_8UC3, cv::Scalar(10, 20, 30));  // OpenCV stores B G R
  bgr.at<cv::Vec3b>(1, 2) = cv::Vec3b(1, 2, 3);
  cv::imwrite(dir.file("f_000.color.png"), bgr);
  DepthImageOptions o;
  o.intrinsics = {500.0, 500.0, 1.0, 0.5};
  const CloudFrame f = load_cloud_file(dir.file("f_000.png"), o);
  ASSERT_EQ(f.rgb.size(), 18u);
  EXPECT_EQ(f.rgb[0], 30);
  EXPECT_EQ(f.rgb[2], 10);
  EXPECT_EQ(f.rgb[15], 3);
  EXPECT_EQ(f.rgb[17], 1);
  // The colour image is no frame of its own, by glob or by folder.
  EXPECT_EQ(expand_cloud_paths(dir.file("f_*.png")).size(), 1u);
  EXPECT_EQ(expand_cloud_paths(dir.path().string()).size(), 1u);
  // Without one, no rgb; with one of another size, an error naming both files.
  cv::imwrite(dir.file("g.png"), cv::Mat(2, 3, CV_16UC1, cv::Scalar(1000)));
  EXPECT_TRUE(load_cloud_file(dir.file("g.png"), o).rgb.empty());
  cv::imwrite(dir.file("g.color.png"), cv::Mat(3, 3, CV_8UC3, cv::Scalar(1, 1, 1)));
  const std::string e = error_of([&] { load_cloud_file(dir.file("g.png"), o); });
  EXPECT_NE(e.find("g.color.png: 3x3, but its depth frame"), std::string::npos) << e;
  EXPECT_NE(e.find("is 3x2"), std::string::npos) << e;
}
