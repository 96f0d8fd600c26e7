// Recording throughput of the MCAP writer alone (no DDS): 640x480 clouds
// (4.9 MB each) written as fast as possible, then fsync'd, so the number is
// what reaches the disk, not just the page cache.
//   vacgrasp_mcap_writer_bench [--dir DIR] [--frames N] [--compression none|zstd|lz4]
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include <vacgrasp/cloud_io/cloud_io.hpp>
#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/mcap/writer.hpp>

namespace {

// A vg::PointCloud in XCDR1 (same layout as the generated codec writes).
std::vector<std::uint8_t> cloud_cdr(std::uint64_t seq, std::uint32_t width, std::uint32_t height) {
  std::vector<std::uint8_t> b = {0, 1, 0, 0};
  auto align = [&](std::size_t n) { while ((b.size() - 4) % n) b.push_back(0); };
  auto put = [&](const void* p, std::size_t n) { align(n); b.insert(b.end(), (const std::uint8_t*)p, (const std::uint8_t*)p + n); };
  const std::int32_t sec = 1;
  const std::uint32_t nsec = 2, frame_len = 4;
  put(&sec, 4); put(&nsec, 4); put(&frame_len, 4);
  b.insert(b.end(), {'c', 'c', 's', 0});
  put(&seq, 8); put(&sec, 4); put(&nsec, 4);
  put(&width, 4); put(&height, 4);
  b.push_back(1);
  const std::uint32_t n = width * height * 3;
  put(&n, 4);
  const std::size_t at = b.size();
  b.resize(at + n * 4u);
  float* xyz = reinterpret_cast<float*>(b.data() + at);
  for (std::uint32_t i = 0; i < n; ++i) xyz[i] = 0.5f + 0.0001f * static_cast<float>((i + seq) % 5000);
  const std::uint32_t zero = 0;
  put(&zero, 4);
  const double k[4] = {525, 525, 319.5, 239.5};
  for (double v : k) put(&v, 8);
  return b;
}

// A vg::PointCloud in XCDR1 from a real scan (NaN for invalid points, as recorded).
std::vector<std::uint8_t> cloud_cdr_from(const vacgrasp::cloud_io::CloudFrame& f, std::uint64_t seq) {
  std::vector<std::uint8_t> b = {0, 1, 0, 0};
  auto align = [&](std::size_t n) { while ((b.size() - 4) % n) b.push_back(0); };
  auto put = [&](const void* p, std::size_t n) { align(n); b.insert(b.end(), (const std::uint8_t*)p, (const std::uint8_t*)p + n); };
  const std::int32_t sec = 1;
  const std::uint32_t nsec = 2, frame_len = 4;
  put(&sec, 4); put(&nsec, 4); put(&frame_len, 4);
  b.insert(b.end(), {'c', 'c', 's', 0});
  put(&seq, 8); put(&sec, 4); put(&nsec, 4);
  put(&f.width, 4); put(&f.height, 4);
  b.push_back(0);
  const std::uint32_t n = static_cast<std::uint32_t>(f.xyz.size());
  put(&n, 4);
  b.insert(b.end(), reinterpret_cast<const std::uint8_t*>(f.xyz.data()), reinterpret_cast<const std::uint8_t*>(f.xyz.data() + n));
  const std::uint32_t zero = 0;
  put(&zero, 4);
  const double k[4] = {525, 525, 319.5, 239.5};
  for (double v : k) put(&v, 8);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vacgrasp::mcap;
  std::string dir = std::filesystem::temp_directory_path().string();
  int frames = 600;  // 20 s of 30 Hz
  std::string compression = "none";
  std::string real_dir;  // folder of real .pcd scans to use as payload
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--dir") dir = argv[i + 1];
    else if (a == "--frames") frames = std::stoi(argv[i + 1]);
    else if (a == "--compression") compression = argv[i + 1];
    else if (a == "--real") real_dir = argv[i + 1];
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  const std::string path = dir + "/vacgrasp_mcap_writer_bench.mcap";
  // Pre-build a few distinct frames so the loop measures the writer, not the generator.
  std::vector<std::vector<std::uint8_t>> pool;
  if (!real_dir.empty()) {
    for (const auto& e : std::filesystem::directory_iterator(real_dir))
      if (e.path().extension() == ".pcd" && pool.size() < 9)
        pool.push_back(cloud_cdr_from(vacgrasp::cloud_io::load_cloud_file(e.path().string()), pool.size()));
    if (pool.empty()) {
      std::cerr << real_dir << ": no .pcd files\n";
      return 2;
    }
  } else {
    for (int i = 0; i < 4; ++i) pool.push_back(cloud_cdr(i, 640, 480));
  }
  WriterOptions options;
  options.compression = parse_compression(compression);
  std::uint64_t bytes = 0;
  const auto t0 = std::chrono::steady_clock::now();
  {
    Writer writer(path, options);
    const auto s = writer.add_schema("vg::PointCloud", "omgidl", "module vg { struct PointCloud { uint32 x; }; };");
    const auto c = writer.add_channel(s, "/camera/cloud", "cdr");
    for (int i = 0; i < frames; ++i) {
      const auto& d = pool[i % pool.size()];
      writer.write_message(c, i, 1'000'000'000ull + i * 33'333'333ull, 0, d.data(), d.size());
      bytes += d.size();
    }
    writer.close();
  }
  const auto t1 = std::chrono::steady_clock::now();
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  const auto t2 = std::chrono::steady_clock::now();
  const double to_os_s = std::chrono::duration<double>(t1 - t0).count();
  const double to_disk_s = std::chrono::duration<double>(t2 - t0).count();
  const auto file_size = std::filesystem::file_size(path);
  // Check nothing was lost.
  Reader reader(path);
  const auto written = reader.statistics() ? reader.statistics()->message_count : 0;
  std::filesystem::remove(path);
  std::cout << std::fixed << std::setprecision(1);
  std::cout << "mcap writer, " << frames << (real_dir.empty() ? " synthetic" : " real (" + real_dir + ")") << " clouds 640x480 (" << bytes / 1e6 << " MB payload), compression "
            << compression << ", file " << file_size / 1e6 << " MB in " << dir << "\n";
  std::cout << "  written to the OS: " << to_os_s << " s -> " << bytes / 1e6 / to_os_s << " MB/s\n";
  std::cout << "  including fsync:   " << to_disk_s << " s -> " << bytes / 1e6 / to_disk_s << " MB/s\n";
  std::cout << "  messages in file:  " << written << " of " << frames << (written == static_cast<std::uint64_t>(frames) ? " (no loss)" : " (LOSS)") << "\n";
  return written == static_cast<std::uint64_t>(frames) ? 0 : 1;
}
