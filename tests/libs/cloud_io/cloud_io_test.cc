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

// ---------------------------------------------------------------------------
// Issue 14 items 1, 2 and 14: hostile or mistaken files give a located error
// before any large allocation; nothing reaches a parser that could crash.

const std::string kXyzHeader = "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

std::string le32(std::uint32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[i] = static_cast<char>(v >> (8 * i));
  return s;
}

TEST(CloudIo, CompressedPcdWithZeroSizesIsRefusedNotCrashed) {
  TempDir dir("cloud_io_lzf0");
  // The 144-byte file: binary_compressed, compressed and uncompressed size 0.
  const std::string f = dir.write("zero.pcd", kXyzHeader + "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\n"
                                              "DATA binary_compressed\n" + le32(0) + le32(0));
  const std::string e = error_of([&] { load_cloud_file(f); });
  EXPECT_NE(e.find("zero.pcd: not a valid pcd file: binary_compressed uncompressed size 0 but 4 points x 12 bytes = 48"),
            std::string::npos)
      << e;
}

TEST(CloudIo, CompressedPcdSizesAreCheckedAgainstTheFileBeforeAllocating) {
  TempDir dir("cloud_io_lzf1");
  const std::string head = kXyzHeader + "WIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary_compressed\n";
  EXPECT_NE(error_of([&] { load_cloud_file(dir.write("a.pcd", head + le32(5) + le32(0xFFFFFFFFu) + "abcde")); })
                .find("uncompressed size 4294967295 but 4 points x 12 bytes = 48"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_cloud_file(dir.write("b.pcd", head + le32(1000) + le32(48) + "abc")); })
                .find("compressed size 1000 but only 3 bytes follow"),
            std::string::npos);
  // A back reference before the start of the output.
  EXPECT_NE(error_of([&] { load_cloud_file(dir.write("c.pcd", head + le32(2) + le32(48) + "\xe0\xff")); })
                .find("does not decompress to 48 bytes"),
            std::string::npos);
}

TEST(CloudIo, CompressedPcdIsDecodedFieldByField) {
  TempDir dir("cloud_io_lzf2");
  // Two points, fields stored one after another (x x y y z z), as one LZF literal run.
  std::string raw;
  for (float v : {1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f}) raw.append(reinterpret_cast<const char*>(&v), 4);
  const std::string lzf = std::string(1, static_cast<char>(raw.size() - 1)) + raw;
  const std::string f = dir.write("ok.pcd", kXyzHeader + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary_compressed\n" +
                                                le32(static_cast<std::uint32_t>(lzf.size())) + le32(24) + lzf);
  const CloudFrame c = load_cloud_file(f);
  ASSERT_EQ(c.xyz.size(), 6u);
  EXPECT_FLOAT_EQ(c.xyz[0], 1.0f);  // x0
  EXPECT_FLOAT_EQ(c.xyz[1], 3.0f);  // y0
  EXPECT_FLOAT_EQ(c.xyz[5], 6.0f);  // z1
}

TEST(CloudIo, HugeOrMalformedCountsAreRefusedBeforeAllocating) {
  TempDir dir("cloud_io_huge");
  auto pcd = [&](const std::string& name, const std::string& dims) {
    return error_of([&] { load_cloud_file(dir.write(name, kXyzHeader + dims + "DATA ascii\n0 0 1\n")); });
  };
  EXPECT_NE(pcd("a.pcd", "WIDTH 1e8\nHEIGHT 1\nPOINTS 100000000\n").find("a.pcd:6: not a valid pcd file: WIDTH: expected a whole number >= 0, got '1e8'"),
            std::string::npos);
  EXPECT_NE(pcd("b.pcd", "WIDTH -1\nHEIGHT 1\nPOINTS 1\n").find("WIDTH: expected a whole number >= 0, got '-1'"),
            std::string::npos);
  EXPECT_NE(pcd("c.pcd", "WIDTH 100000000\nHEIGHT 1\nPOINTS 100000000\n")
                .find("c.pcd: POINTS 100000000 is more than max_input_points (16777216)"),
            std::string::npos);
  EXPECT_NE(pcd("d.pcd", "WIDTH 4000000000\nHEIGHT 4000000000\nPOINTS 1\n").find("WIDTH x HEIGHT"), std::string::npos);
  EXPECT_NE(error_of([&] {
              load_cloud_file(dir.write("e.pcd", "FIELDS x y z\nSIZE 4 4 4000000\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n"));
            }).find("SIZE of 'z': expected 1, 2, 4 or 8, got 4000000"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              load_cloud_file(dir.write("f.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 99999999999\nWIDTH 1\nPOINTS 1\nDATA ascii\n"));
            }).find("COUNT of 'z': expected 1 to 4096"),
            std::string::npos);
  // The limit is configurable.
  DepthImageOptions small;
  small.max_points = 2;
  EXPECT_NE(error_of([&] {
              load_cloud_file(dir.write("g.pcd", kXyzHeader + "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n0 0 1\n0 0 1\n0 0 1\n"), small);
            }).find("POINTS 3 is more than max_input_points (2)"),
            std::string::npos);
  // Binary data shorter than the header says.
  EXPECT_NE(error_of([&] { load_cloud_file(dir.write("h.pcd", kXyzHeader + "WIDTH 1000\nHEIGHT 1\nPOINTS 1000\nDATA binary\nxyz")); })
                .find("needs 12000 bytes, the file has 3"),
            std::string::npos);
}

TEST(CloudIo, PlyWithHugeOrNegativeVertexCountIsRefused) {
  TempDir dir("cloud_io_plyhuge");
  auto ply = [&](const std::string& name, const std::string& count, const std::string& format) {
    return error_of([&] {
      load_cloud_file(dir.write(name, "ply\nformat " + format + " 1.0\nelement vertex " + count +
                                          "\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 1\n"));
    });
  };
  EXPECT_NE(ply("a.ply", "4000000000", "binary_little_endian").find("a.ply: vertex count 4000000000 is more than max_input_points"),
            std::string::npos);
  EXPECT_NE(ply("b.ply", "-1", "ascii").find("b.ply:3: not a valid ply file: element: expected"), std::string::npos);
  EXPECT_NE(ply("c.ply", "1000", "binary_little_endian").find("1000 vertices of at least 12 bytes do not fit the 6 bytes"),
            std::string::npos);
  EXPECT_NE(ply("d.ply", "2", "ascii").find("the data ends inside element 'vertex' 1"), std::string::npos);
  EXPECT_NE(ply("e.ply", "1000", "ascii").find("1000 vertices cannot fit the 6 bytes"), std::string::npos);
}

TEST(CloudIo, HugePngIsRefusedFromItsHeaderBeforeDecoding) {
  TempDir dir("cloud_io_pnghuge");
  // A PNG header (signature + IHDR) declaring 23000 x 23000 16-bit grayscale pixels.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR", 8);
  png += std::string("\0\0\x59\xd8\0\0\x59\xd8\x10\0\0\0\0", 13);
  png += std::string(4, '\0');  // CRC (not reached)
  DepthImageOptions o;
  o.intrinsics = {500, 500, 1, 1};
  const std::string e = error_of([&] { load_cloud_file(dir.write("big.png", png), o); });
  EXPECT_NE(e.find("big.png: image of 23000x23000 pixels: 529000000 is more than max_input_points (16777216)"),
            std::string::npos)
      << e;
}

TEST(CloudIo, SixteenBitColourPngIsRefusedAsDepth) {
  TempDir dir("cloud_io_png16rgb");
  cv::imwrite(dir.file("rgb16.png"), cv::Mat(2, 2, CV_16UC3, cv::Scalar(1000, 2000, 3000)));
  DepthImageOptions o;
  o.intrinsics = {500, 500, 1, 1};
  const std::string e = error_of([&] { load_cloud_file(dir.file("rgb16.png"), o); });
  EXPECT_NE(e.find("rgb16.png: a depth image must be 16-bit single-channel grayscale (got a 16-bit RGB PNG)"),
            std::string::npos)
      << e;
}

TEST(CloudIo, PngWithoutIntrinsicsNamesTheFile) {
  TempDir dir("cloud_io_pngk2");
  cv::imwrite(dir.file("d.png"), cv::Mat(2, 2, CV_16UC1, cv::Scalar(1000)));
  const std::string e = error_of([&] { load_cloud_file(dir.file("d.png")); });
  EXPECT_NE(e.find(dir.file("d.png") + ": a depth image needs camera intrinsics"), std::string::npos) << e;
}

TEST(CloudIo, PcdWithIntegerXyzIsRefused) {
  TempDir dir("cloud_io_u8");
  const std::string e = error_of([&] {
    load_cloud_file(dir.write("u8.pcd", "FIELDS x y z\nSIZE 1 1 1\nTYPE U U U\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n"));
  });
  EXPECT_NE(e.find("u8.pcd: field 'x' must be a float (TYPE F, SIZE 4 or 8, COUNT 1), got TYPE U SIZE 1 COUNT 1"),
            std::string::npos)
      << e;
}

TEST(CloudIo, AsciiPcdDataLinesMustMatchPointsAndBeNumbers) {
  TempDir dir("cloud_io_lines");
  const std::string head = kXyzHeader + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n";
  EXPECT_NE(error_of([&] { load_cloud_file(dir.write("more.pcd", head + "0 0 1\n0 0 2\n0 0 3\n")); })
                .find("more.pcd:12: not a valid pcd file: more data lines than POINTS (2)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_cloud_file(dir.write("fewer.pcd", head + "0 0 1\n")); })
                .find("fewer.pcd: not a valid pcd file: 1 data lines but POINTS = 2"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_cloud_file(dir.write("word.pcd", head + "0 0 1\n0 abc 2\n")); })
                .find("word.pcd:11: not a valid pcd file: expected a number, got 'abc'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { load_cloud_file(dir.write("short.pcd", head + "0 0 1\n0 2\n")); })
                .find("short.pcd:11: not a valid pcd file: 2 values, a point has 3"),
            std::string::npos);
  const CloudFrame ok = load_cloud_file(dir.write("ok.pcd", head + "0 0 1\n\n0.5 nan 2\n"));
  EXPECT_FLOAT_EQ(ok.xyz[3], 0.5f);
  EXPECT_TRUE(std::isnan(ok.xyz[4]));
}

TEST(CloudIo, DevicesAndFifosAreNotReadAsClouds) {
  TempDir dir("cloud_io_dev");
  const std::string link = dir.file("zero.pcd");
  std::filesystem::create_symlink("/dev/zero", link);
  EXPECT_NE(error_of([&] { load_cloud_file(link); }).find("expected a regular file"), std::string::npos);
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
