// An image grid for an unorganized cloud by re-projection (regrid.hpp,
// docs/perception.md "Unorganized clouds").
//
// A depth camera's cloud in its own frame is a back-projected image: point i of
// pixel (u, v) has the ray (x/z, y/z) = ((u - cx)/fx, (v - cy)/fy). That holds
// for structured light, stereo and ToF alike (each delivers a rectified or
// undistorted depth image; an unrectified one is close to it, the pitch varying
// by a few % over the image) and does not depend on depth, so cropping the
// cloud or removing its NaNs leaves the rays of the points that remain on that
// lattice. The pass estimates the lattice from the rays:
//  1. pitch: for a sample of points, the nearest other ray within 26.6 deg of
//     each axis (a hash of ray cells); the median spacing per axis is the pixel
//     pitch (1/fx, 1/fy). Holes only make a few spacings 2-3 pitches long.
//  2. phase: the circular mean of ray / pitch (mod 1) over the sample; then a
//     least-squares line ray = pitch * pixel + offset over all points refines
//     pitch and offset (a 1e-5 pitch error would shift the far side of a
//     640-pixel image by 0.01 pixel; the fit removes even that).
//  3. placement: each point to its pixel; in a pixel taken twice the nearer
//     point stays (what the camera would see); pixels without a point stay NaN.
//     A side of the grid where the points thin out (not a field-of-view cut)
//     gets one empty line, so its clusters are not flagged cut by the border.
// Refusals (the cloud then goes to the voxel path, and the caller says so):
// too few points, points at or behind the camera plane or beyond +-80 deg,
// no regular spacing, a grid far sparser than the points, or points hidden
// behind a nearer surface on their own ray (a single viewpoint never sees those:
// merged views, or a frame whose origin is not the camera).
#include "vacgrasp/perception/regrid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <sstream>
#include <tuple>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "internal.hpp"

namespace vacgrasp::perception {

namespace {

// The pitch is a median over neighbour pairs; below this many points no object
// of cluster_min_points (default 50) and a table could be in the cloud anyway.
constexpr std::size_t kMinPoints = 100;
// |x/z| or |y/z| beyond tan 80 deg: a pinhole grid there stretches pixels by
// more than 30x; no depth camera sees that wide (the widest ToF: +-60 deg).
constexpr double kMaxRayTan = 5.671;
// Points whose neighbours give the pitch: the median of 4096 spacings is exact
// on a lattice and within ~1 % of the middle on a distorted one, for little work.
constexpr std::size_t kPitchSamples = 4096;
// A neighbour is along an axis when its offset is within atan(0.5) = 26.57 deg of
// it: the lattice's diagonals (45 deg) and, with holes, the knight's move
// (exactly 26.57 deg, excluded by the strict test) are not spacings.
constexpr double kConeTan = 0.5;
// Regular spacing: the share of spacings within 25 % of the median. A pinhole
// lattice, holes and all, gives > 0.9, a lens-distorted one (+-10 % pitch) > 0.8;
// rays without a lattice (views merged, voxel centroids) give Rayleigh-like
// spacings, about 0.35 of them in that band.
constexpr double kRegularBand = 0.25;
constexpr double kMinRegularity = 0.5;
// Points per grid pixel: a depth image cropped to its table and stripped of
// NaNs keeps far more than 1 in 16 of its pixels (the mOSD clouds: 1 in 2); a
// sparser grid means the pitch is much finer than the points: not an image.
constexpr double kMinFill = 1.0 / 16;
// A dropped point farther than the kept one of its pixel by more than 10 pitches
// times the range is not on the kept point's surface (a surface at 84 deg to the
// ray, tan 84 deg = 9.5, changes depth by less across one pixel): it is behind
// another surface on the same ray, which one viewpoint cannot see.
constexpr double kHiddenSlope = 10.0;
// A single view meets that only where a collision (a distorted lattice) falls on
// a depth edge: far below 1 % of the points. Merged views: the other view's back
// faces and the table in the objects' shadows, several % at least.
constexpr double kMaxHiddenShare = 0.01;

// Padding bound (RegridOptions::pad_left_px / pad_top_px): a phase needs fewer
// lines than the organized path's step; the bound keeps the grid's size in range.
constexpr std::uint32_t kMaxPadPx = 4096;

// Nearest integer, halves away from zero (std::lround's rule), inline: std::round
// and std::lround are library calls without SSE4.1, 20+ instructions per point.
inline long round_to_long(double x) { return static_cast<long>(x + (x >= 0 ? 0.5 : -0.5)); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

RegriddedCloud refuse(RegriddedCloud out, const std::string& why) {
  out.ok = false;
  out.refused = why;
  out.cloud = Cloud{};
  out.source.clear();
  out.stats.gridded = false;
  out.stats.refused = why;
  return out;
}

std::string percent(double share) {
  std::ostringstream s;
  s.precision(share < 0.1 ? 2 : 3);
  s << 100.0 * share << " %";
  return s.str();
}

// Scratch buffers the pass writes in full before reading: not value-initialized
// (zeroing is a memset of several MB per frame, for nothing).
template <class T>
std::unique_ptr<T[]> scratch(std::size_t n) {
  return std::unique_ptr<T[]>(new T[n]);
}

// v = n copies of `value`, built by appending a 1 KiB block: std::vector's own
// fill is a scalar loop (one element a store), and a memset / memmove of
// several MB runs as `rep stos` / `rep movs`, which callgrind counts per byte
// (a 640 x 480 grid's NaN fill alone: 3.7 M); blocks below glibc's 2 KiB
// rep-threshold take its 32-byte vector stores.
template <class T>
void assign_filled(std::vector<T>& v, std::size_t n, T value) {
  constexpr std::size_t kBlock = 1024 / sizeof(T);
  T block[kBlock];
  std::fill_n(block, kBlock, value);
  v.clear();
  v.reserve(n);
  while (v.size() < n) v.insert(v.end(), block, block + std::min(kBlock, n - v.size()));
}

// Pixel numbers on one axis: the least-squares line ray = pitch * k + offset
// through the rounded pixel numbers k = round((ray - offset) / pitch), refined
// once (two fits, then every point's k from the result). On return `k` holds
// every point's pixel number for the returned pitch and offset.
//
// Each fit sums over every point in input order, so pitch and offset are
// exactly those of fitting twice and rounding a third time; the rounding passes
// are skipped where they provably give the k already held: if every x = (ray -
// offset) / pitch of the last rounding was within d of its k, and the new
// pitch and offset move x by at most D (x changes linearly in the ray, so D is
// the larger move at the rays' two ends), d + D < 0.5 leaves every k as it was
// (0.25: far beyond the rounding of x, ~1e-16 of it). On an image's rays d is
// about 0 and a pass costs ~20 instructions a point; a lens-distorted lattice
// (d up to 0.5) takes the passes.
struct LatticeSums {
  double sk = 0, sr = 0, skk = 0, skr = 0;
};

// Every ray's k for (pitch, offset) into k, the fit's sums into s when kSum;
// returns max |x - k|. kCheap: k = floor(x + 0.5) by one addition of
// 2^21 + 0.5 (x within +-2^20; the caller checks), which differs from
// round_to_long only where x is within 1e-9 of a half pixel: then the returned
// max |x - k| is about 0.5 and the caller takes the exact rounding instead.
template <bool kSum, bool kCheap>
double round_all(const double* ray, std::size_t n, double pitch, double offset, long* k, LatticeSums& s) {
  constexpr double kShift = 2097152.0;  // 2^21
  const double inv = 1.0 / pitch;
  double d = 0, sk = 0, sr = 0, skk = 0, skr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = ray[i], x = (r - offset) * inv;
    const long ki = kCheap ? static_cast<long>(x + (kShift + 0.5)) - static_cast<long>(kShift) : round_to_long(x);
    k[i] = ki;
    const auto kd = static_cast<double>(ki);
    d = std::max(d, std::abs(x - kd));
    if (kSum) sk += kd, sr += r, skk += kd * kd, skr += kd * r;
  }
  if (kSum) s = {sk, sr, skk, skr};
  return d;
}

// round_all with the cheap rounding where it is provably the same.
template <bool kSum>
double round_all(const double* ray, std::size_t n, double rmin, double rmax, double pitch, double offset, long* k,
                 LatticeSums& s) {
  const double inv = 1.0 / pitch;  // x rises with the ray: its extremes are at the extreme rays
  if (std::max(std::abs((rmin - offset) * inv), std::abs((rmax - offset) * inv)) < 1048576.0) {
    const double d = round_all<kSum, true>(ray, n, pitch, offset, k, s);
    if (d < 0.49) return d;
  }
  return round_all<kSum, false>(ray, n, pitch, offset, k, s);
}

// One fit from the sums of k rounded with (pitch, offset), max |x - k| = d:
// first = false when it is no refinement (pitch and offset stay); else pitch
// and offset move to it, and second = true when k still holds their rounding
// (see above).
std::pair<bool, bool> refit(const LatticeSums& s, double d, std::size_t n, double rmin, double rmax, double& pitch,
                            double& offset) {
  const double nd = static_cast<double>(n);
  const double det = nd * s.skk - s.sk * s.sk;
  if (!(det > 0)) return {false, true};
  const double p = (nd * s.skr - s.sk * s.sr) / det;
  if (!(p > 0) || std::abs(p / pitch - 1.0) > 0.05) return {false, true};  // a fit that moves the pitch 5 % is not a refinement
  const double o = (s.sr - p * s.sk) / nd;
  const double inv0 = 1.0 / pitch, inv1 = 1.0 / p;
  auto x_move = [&](double r) { return std::abs((r - o) * inv1 - (r - offset) * inv0); };
  const double reach = std::max(std::abs((rmin - o) * inv1), std::abs((rmax - o) * inv1));
  // (x beyond 1e12 pixels: its own rounding is no longer small; take the pass.)
  const bool kept = reach < 1e12 && d + std::max(x_move(rmin), x_move(rmax)) < 0.25;
  pitch = p;
  offset = o;
  return {true, kept};
}

void fit_axis(const double* ray, std::size_t n, double rmin, double rmax, double& pitch, double& offset, long* k) {
  LatticeSums s;
  double d = round_all<true>(ray, n, rmin, rmax, pitch, offset, k, s);
  auto [moved, kept] = refit(s, d, n, rmin, rmax, pitch, offset);
  // The second fit: from the same k the same sums, so the same fit (nothing to do).
  if (!moved || kept) return;
  d = round_all<true>(ray, n, rmin, rmax, pitch, offset, k, s);
  std::tie(moved, kept) = refit(s, d, n, rmin, rmax, pitch, offset);
  if (!kept) round_all<false>(ray, n, rmin, rmax, pitch, offset, k, s);
}

// The cheap rounding of round_all (kCheap).
inline long floor_half(double x) {
  constexpr double kShift = 2097152.0;  // 2^21
  return static_cast<long>(x + (kShift + 0.5)) - static_cast<long>(kShift);
}

// One input point to its grid pixel, for both placements. Where the pixel holds
// a point already (a collision: true returned, with both points' ranges) the
// nearer stays, as the camera would have seen it. Pointers copied into the
// object (locals of the caller once inlined): the colour stores (bytes) could
// alias anything the loop reads through `out`.
template <bool kRgb>
struct PixelPlacer {
  PixelPlacer(const CloudView& cloud, RegriddedCloud& out)
      : in(cloud.xyz), in_rgb(cloud.rgb), xyz(out.cloud.xyz.data()), rgb(kRgb ? out.cloud.rgb.data() : nullptr),
        source(out.source.data()) {}
  static float range(const float* p) { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]); }
  bool put(std::size_t px, std::uint32_t j, float& r, float& kept) const {
    const float* p = in + 3 * static_cast<std::size_t>(j);
    const bool collision = source[px] != RegriddedCloud::kHole;
    if (collision) {
      r = range(p), kept = range(in + 3 * static_cast<std::size_t>(source[px]));
      if (r >= kept) return true;
    }
    source[px] = j;
    // Fixed-size copies: inlined as one 8 + one 4 byte (2 + 1 for the colour)
    // load and store, instead of one per element.
    std::memcpy(xyz + 3 * px, p, 3 * sizeof(float));
    if (kRgb) std::memcpy(rgb + 3 * px, in_rgb + 3 * static_cast<std::size_t>(j), 3);
    return collision;
  }
  const float* const in;
  const std::uint8_t* const in_rgb;
  float* const xyz;
  std::uint8_t* const rgb;
  std::uint32_t* const source;
};

// Placement and the first fit's rounding in one pass (regrid_unorganized's
// common case, see there): every point's k on both axes from the phase's pitch
// and offset (floor_half), the fit's sums and max |x - k| per axis, and the
// point to pixel (ku - umin, kv - vmin). Where two points meet the nearer
// stays; the pair's ranges go to near_far, since which of them counts as
// hidden depends on the final pitch.
template <bool kRgb>
void place_fused(const CloudView& cloud, const double* ra, const double* rb, const std::uint32_t* idx, std::size_t n,
                 const double (&lattice)[4], long umin, long vmin, std::size_t W, LatticeSums (&sums)[2], double (&d)[2],
                 std::vector<std::pair<float, float>>& near_far, RegriddedCloud& out) {
  const double oa = lattice[1], inva = 1.0 / lattice[0], ob = lattice[3], invb = 1.0 / lattice[2];
  const PixelPlacer<kRgb> placer(cloud, out);
  std::size_t placed = 0, collisions = 0;
  auto put = [&](long ku, long kv, std::size_t i) {
    const std::size_t px = static_cast<std::size_t>(kv - vmin) * W + static_cast<std::size_t>(ku - umin);
    float r = 0, kept = 0;
    if (placer.put(px, idx[i], r, kept)) {
      ++collisions;
      near_far.emplace_back(std::min(r, kept), std::max(r, kept));
    } else {
      ++placed;
    }
  };
#if defined(__SSE2__)
  // Both axes in one SSE2 register (lane 0: u, lane 1: v): every lane does the
  // scalar loop's operations in the scalar loop's order (IEEE-exact per lane,
  // no FMA at this target), so sums, d and k are bit for bit the scalar ones.
  // floor_half's truncation: x + 2^21 + 0.5 is in (2^20, 3 * 2^20 + 1) for
  // |x| < 2^20 (the caller checks), so the 32-bit truncation is the 64-bit one.
  const __m128d o = _mm_set_pd(ob, oa), inv = _mm_set_pd(invb, inva), shift = _mm_set1_pd(2097152.0 + 0.5);
  const __m128i unshift = _mm_set1_epi32(2097152);
  const __m128d no_sign = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
  __m128d dd = _mm_setzero_pd(), sk = dd, sr = dd, skk = dd, skr = dd;
  for (std::size_t i = 0; i < n; ++i) {
    const __m128d r = _mm_loadh_pd(_mm_load_sd(ra + i), rb + i);
    const __m128d x = _mm_mul_pd(_mm_sub_pd(r, o), inv);
    const __m128i k = _mm_sub_epi32(_mm_cvttpd_epi32(_mm_add_pd(x, shift)), unshift);
    const __m128d kd = _mm_cvtepi32_pd(k);
    dd = _mm_max_pd(_mm_and_pd(_mm_sub_pd(x, kd), no_sign), dd);  // std::max(d, |x - k|)
    sk = _mm_add_pd(sk, kd), sr = _mm_add_pd(sr, r);
    skk = _mm_add_pd(skk, _mm_mul_pd(kd, kd)), skr = _mm_add_pd(skr, _mm_mul_pd(kd, r));
    put(_mm_cvtsi128_si32(k), _mm_cvtsi128_si32(_mm_shuffle_epi32(k, 1)), i);
  }
  double lo[4], hi[4], dl[2];
  _mm_storel_pd(lo, sk), _mm_storeh_pd(hi, sk), _mm_storel_pd(lo + 1, sr), _mm_storeh_pd(hi + 1, sr);
  _mm_storel_pd(lo + 2, skk), _mm_storeh_pd(hi + 2, skk), _mm_storel_pd(lo + 3, skr), _mm_storeh_pd(hi + 3, skr);
  _mm_storel_pd(dl, dd), _mm_storeh_pd(dl + 1, dd);
  sums[0] = {lo[0], lo[1], lo[2], lo[3]}, sums[1] = {hi[0], hi[1], hi[2], hi[3]};
  d[0] = dl[0], d[1] = dl[1];
#else
  double da = 0, db = 0, ska = 0, sra = 0, skka = 0, skra = 0, skb = 0, srb = 0, skkb = 0, skrb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = ra[i], b = rb[i], xa = (a - oa) * inva, xb = (b - ob) * invb;
    const long ku = floor_half(xa), kv = floor_half(xb);
    const auto kda = static_cast<double>(ku), kdb = static_cast<double>(kv);
    da = std::max(da, std::abs(xa - kda)), db = std::max(db, std::abs(xb - kdb));
    ska += kda, sra += a, skka += kda * kda, skra += kda * a;
    skb += kdb, srb += b, skkb += kdb * kdb, skrb += kdb * b;
    put(ku, kv, i);
  }
  sums[0] = {ska, sra, skka, skra}, sums[1] = {skb, srb, skkb, skrb};
  d[0] = da, d[1] = db;
#endif
  out.stats.placed = placed, out.stats.collisions = collisions;
}

// Step 3's placement: each point to its pixel, the nearer one where two meet.
// A pixel's range is that of the point it holds, computed again on a collision
// (rare) rather than kept per pixel. Everything in locals: the colour stores
// (bytes) could alias anything the loop reads from memory.
template <bool kRgb>
void place_points(const CloudView& cloud, const std::uint32_t* idx, const long* ku, const long* kv, std::size_t n,
                  long umin, long vmin, std::size_t W, double hidden_step, RegriddedCloud& out) {
  const PixelPlacer<kRgb> placer(cloud, out);
  std::size_t placed = 0, collisions = 0, hidden = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t px = static_cast<std::size_t>(kv[i] - vmin) * W + static_cast<std::size_t>(ku[i] - umin);
    float r = 0, kept = 0;
    if (placer.put(px, idx[i], r, kept)) {
      ++collisions;
      const float near = std::min(r, kept), far = std::max(r, kept);
      if (far - near > hidden_step * near) ++hidden;
    } else {
      ++placed;
    }
  }
  out.stats.placed = placed, out.stats.collisions = collisions, out.stats.hidden = hidden;
}

}  // namespace

RegriddedCloud regrid_unorganized(const CloudView& cloud, const RegridOptions& options) {
  RegriddedCloud out;
  out.stats.attempted = true;
  const std::size_t n_in = cloud.xyz ? cloud.size() : 0;
  if (options.pad_left_px > kMaxPadPx || options.pad_top_px > kMaxPadPx)
    return refuse(std::move(out), "pad_left_px / pad_top_px: expected <= " + std::to_string(kMaxPadPx) + ", got " +
                                      std::to_string(options.pad_left_px) + " / " + std::to_string(options.pad_top_px));
  if (n_in > options.max_points)
    return refuse(std::move(out), std::to_string(n_in) + " points, more than max_input_points (" +
                                      std::to_string(options.max_points) + ")");
  // Rays of the finite points, and their bounding box (one pass).
  const auto ra = scratch<double>(n_in), rb = scratch<double>(n_in);
  const auto idx = scratch<std::uint32_t>(n_in);
  std::size_t n = 0, behind = 0, wide = 0;
  double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
  // A point that fails the fast test: skipped when not finite, else counted as
  // behind the camera or too wide (both refuse the cloud below).
  auto sort_out = [&](const float* p) {
    if (!detail::finite3(p)) return;
    if (!(p[2] > 0.0f))
      ++behind;
    else
      ++wide;
  };
#if defined(__SSE2__)
  // Both rays of a point in one register (lane 0: a, lane 1: b): the same
  // divisions, tests and min / max as the scalar loop below, lane by lane.
  {
    const __m128d no_sign = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL)), bound = _mm_set1_pd(kMaxRayTan);
    __m128d lo = _mm_set1_pd(INFINITY), hi = _mm_set1_pd(-INFINITY);
    for (std::size_t i = 0; i < n_in; ++i) {
      const float* p = cloud.xyz + 3 * i;
      const __m128d xy = _mm_cvtps_pd(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(p)));
      const __m128d ab = _mm_div_pd(xy, _mm_set1_pd(static_cast<double>(p[2])));
      const int within = _mm_movemask_pd(_mm_cmple_pd(_mm_and_pd(ab, no_sign), bound));
      if (!(p[2] > 0.0f && p[2] < INFINITY && within == 3)) {
        sort_out(p);
        continue;
      }
      _mm_storel_pd(ra.get() + n, ab), _mm_storeh_pd(rb.get() + n, ab);
      idx[n] = static_cast<std::uint32_t>(i), ++n;
      lo = _mm_min_pd(ab, lo), hi = _mm_max_pd(ab, hi);  // std::min(lo, ab), std::max(hi, ab)
    }
    _mm_storel_pd(&amin, lo), _mm_storeh_pd(&bmin, lo), _mm_storel_pd(&amax, hi), _mm_storeh_pd(&bmax, hi);
  }
#else
  for (std::size_t i = 0; i < n_in; ++i) {
    const float* p = cloud.xyz + 3 * i;
    const double a = p[0] / static_cast<double>(p[2]), b = p[1] / static_cast<double>(p[2]);
    // 0 < z < inf and both rays within the bound: the point is finite (x = a z),
    // in front and not too wide; anything else is sorted out as it fails.
    if (!(p[2] > 0.0f && p[2] < INFINITY && std::abs(a) <= kMaxRayTan && std::abs(b) <= kMaxRayTan)) {
      sort_out(p);
      continue;
    }
    ra[n] = a, rb[n] = b, idx[n] = static_cast<std::uint32_t>(i), ++n;
    amin = std::min(amin, a), amax = std::max(amax, a), bmin = std::min(bmin, b), bmax = std::max(bmax, b);
  }
#endif
  out.stats.points = n;
  if (behind > 0)
    return refuse(std::move(out), std::to_string(behind) + " point(s) at or behind the camera plane (z <= 0): not a cloud in the camera frame");
  if (wide > 0)
    return refuse(std::move(out), std::to_string(wide) + " point(s) more than 80 deg off the optical axis: not a pinhole camera's view");
  if (n < kMinPoints)
    return refuse(std::move(out), std::to_string(n) + " finite point(s): too few to estimate a pixel pitch (need " +
                                      std::to_string(kMinPoints) + ")");

  // 1. Pitch. Ray cells of the mean spacing the bounding box allows (not finer
  // than the real pitch, since the points cannot fill more than their box).
  const double span_a = amax - amin, span_b = bmax - bmin;
  if (!(span_a > 0) || !(span_b > 0))
    return refuse(std::move(out), "all rays on one line (ray extent " + std::to_string(span_a) + " x " +
                                      std::to_string(span_b) + "): no image to grid");
  const double cell = std::sqrt(span_a * span_b / static_cast<double>(n));
  const auto cw = static_cast<std::size_t>(span_a / cell) + 1, ch = static_cast<std::size_t>(span_b / cell) + 1;
  // Cell column / row of a ray (a signed conversion: cheaper than to size_t, and
  // the values are small and >= 0).
  const double inv_cell = 1.0 / cell;
  auto col_of = [&](double a) { return std::min(cw - 1, static_cast<std::size_t>(static_cast<std::int64_t>((a - amin) * inv_cell))); };
  auto row_of = [&](double b) { return std::min(ch - 1, static_cast<std::size_t>(static_cast<std::int64_t>((b - bmin) * inv_cell))); };
  // Counting sort of the points by cell: counted into start[c + 2], summed so
  // start[c + 1] is where cell c begins, and each point placed advances it, so
  // that afterwards start[c] is where cell c begins (no copy of the offsets).
  std::vector<std::uint32_t> start;
  assign_filled(start, cw * ch + 2, std::uint32_t{0});  // (not a memset: see assign_filled)
  const auto order = scratch<std::uint32_t>(n), cell_of = scratch<std::uint32_t>(n);
  auto count_cell = [&](std::size_t i, std::uint32_t c) {
    cell_of[i] = c;
    ++start[c + 2];
  };
#if defined(__SSE2__)
  // Column and row in one register: min(cw - 1, trunc(t)) = trunc(min(t, cw - 1))
  // for t >= 0, and the 32-bit truncation is the 64-bit one below 2^30.
  if (cw < (std::size_t{1} << 30) && ch < (std::size_t{1} << 30)) {
    const __m128d box0 = _mm_set_pd(bmin, amin), inv_c = _mm_set1_pd(inv_cell);
    const __m128d last = _mm_set_pd(static_cast<double>(ch - 1), static_cast<double>(cw - 1));
    for (std::size_t i = 0; i < n; ++i) {
      const __m128d r = _mm_loadh_pd(_mm_load_sd(ra.get() + i), rb.get() + i);
      const __m128i cr = _mm_cvttpd_epi32(_mm_min_pd(_mm_mul_pd(_mm_sub_pd(r, box0), inv_c), last));
      const auto col = static_cast<std::uint32_t>(_mm_cvtsi128_si32(cr));
      const auto row = static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(cr, 1)));
      count_cell(i, row * static_cast<std::uint32_t>(cw) + col);
    }
  } else
#endif
  {
    for (std::size_t i = 0; i < n; ++i) count_cell(i, static_cast<std::uint32_t>(row_of(rb[i]) * cw + col_of(ra[i])));
  }
  for (std::size_t c = 2; c < cw * ch + 2; ++c) start[c] += start[c - 1];
  for (std::size_t i = 0; i < n; ++i) order[start[cell_of[i] + 1]++] = static_cast<std::uint32_t>(i);
  // The 5 x 5 cells around a sample reach 2 cells: the axis pitch is found even
  // when one axis' pitch is up to 4x the other's (the cell is their mean). The
  // inner 3 x 3 first: a point of the outer ring is more than a cell away along
  // one axis (and, to count for the other axis, more than two cells along it), so
  // once both spacings are below a cell the ring cannot shorten them (0.99: the
  // cell edges' rounding).
  std::vector<double> spacing_a, spacing_b;
  const std::size_t stride = std::max<std::size_t>(1, n / kPitchSamples);
  for (std::size_t i = 0; i < n; i += stride) {
    const long cx = static_cast<long>(cell_of[i] % cw), cy = static_cast<long>(cell_of[i] / cw);
    double best_a = INFINITY, best_b = INFINITY;
    auto scan = [&](long reach, bool ring_only) {
      for (long dy = -reach; dy <= reach; ++dy)
        for (long dx = -reach; dx <= reach; ++dx) {
          if (ring_only && std::abs(dx) < reach && std::abs(dy) < reach) continue;
          const long x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= static_cast<long>(cw) || y >= static_cast<long>(ch)) continue;
          const std::size_t c = static_cast<std::size_t>(y) * cw + static_cast<std::size_t>(x);
          for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
            const std::uint32_t j = order[k];
            const double da = std::abs(ra[j] - ra[i]), db = std::abs(rb[j] - rb[i]);
            if (db < kConeTan * da) best_a = std::min(best_a, da);
            if (da < kConeTan * db) best_b = std::min(best_b, db);
          }
        }
    };
    scan(1, false);
    if (!(best_a <= 0.99 * cell && best_b <= 0.99 * cell)) scan(2, true);
    if (std::isfinite(best_a)) spacing_a.push_back(best_a);
    if (std::isfinite(best_b)) spacing_b.push_back(best_b);
  }
  const std::size_t samples = (n + stride - 1) / stride;
  if (spacing_a.size() < samples / 4 || spacing_b.size() < samples / 4)
    return refuse(std::move(out), "no neighbouring rays along the image axes (" + std::to_string(spacing_a.size()) + " and " +
                                      std::to_string(spacing_b.size()) + " of " + std::to_string(samples) +
                                      " sampled points have one): not a depth image");
  double pitch_a = median(spacing_a), pitch_b = median(spacing_b);
  std::size_t regular = 0;
  for (double s : spacing_a) regular += std::abs(s / pitch_a - 1.0) <= kRegularBand ? 1 : 0;
  for (double s : spacing_b) regular += std::abs(s / pitch_b - 1.0) <= kRegularBand ? 1 : 0;
  out.stats.regularity = static_cast<double>(regular) / static_cast<double>(spacing_a.size() + spacing_b.size());
  if (out.stats.regularity < kMinRegularity)
    return refuse(std::move(out), "no regular pixel spacing: " + percent(out.stats.regularity) +
                                      " of the neighbour spacings within 25 % of the median (a depth image: > 80 %)");

  // 2. Phase (circular mean over the sample); the least-squares lattice
  // follows with the placement (3).
  auto phase = [&](const double* ray, double pitch, double& coherence) {
    double c = 0, s = 0;
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; i += stride, ++m) {
      const double t = 2.0 * M_PI * ray[i] / pitch;
      c += std::cos(t), s += std::sin(t);
    }
    coherence = std::hypot(c, s) / static_cast<double>(m);
    return std::atan2(s, c) / (2.0 * M_PI) * pitch;  // the offset of pixel 0's ray
  };
  double offset_a = phase(ra.get(), pitch_a, out.stats.lattice_u), offset_b = phase(rb.get(), pitch_b, out.stats.lattice_v);

  // 3. Placement. k rises with the ray, so the extreme rays give the extreme
  // pixel numbers. The grid's border: the organized path flags a cluster on it
  // as cut by the image border (QUALITY_CUT_BY_BORDER). An outermost line at
  // least half full is where the sensor's field of view cut the scene (the
  // table runs into it); a sparser one is only where the points end (out of
  // range, cropped, NaNs removed: a bottle top that is the cloud's highest
  // point is not cut), so that side gets one empty line and a cluster there is
  // not flagged. The points of an outermost line lie in the ray cells within its
  // ray range (0.01 pixel and one cell of margin): only those cells are counted.
  // Returns umin, umax, vmin, vmax of the grid (padding included) for the
  // lattice {pitch_a, offset_a, pitch_b, offset_b} and its k of point j.
  auto grid_frame = [&](const double (&lat)[4], long umin, long umax, long vmin, long vmax, auto&& k_u, auto&& k_v) {
    auto cells_before = [&](double r, double r0) {  // cell lines [0, c] hold every ray <= r
      return std::min<std::size_t>(static_cast<std::size_t>(std::max(0.0, (r - r0) * inv_cell)) + 1, 1u << 31);
    };
    auto cells_from = [&](double r, double r0) {  // cell lines [c, end) hold every ray >= r
      const double c = (r - r0) * inv_cell - 1.0;
      return c <= 0 ? std::size_t{0} : static_cast<std::size_t>(std::min(c, 4.0e9));
    };
    const std::size_t left_to = std::min(cw - 1, cells_before(lat[1] + (static_cast<double>(umin) + 0.51) * lat[0], amin));
    const std::size_t right_from = std::min(cw - 1, cells_from(lat[1] + (static_cast<double>(umax) - 0.51) * lat[0], amin));
    const std::size_t top_to = std::min(ch - 1, cells_before(lat[3] + (static_cast<double>(vmin) + 0.51) * lat[2], bmin));
    const std::size_t bottom_from = std::min(ch - 1, cells_from(lat[3] + (static_cast<double>(vmax) - 0.51) * lat[2], bmin));
    std::size_t left = 0, right = 0, top = 0, bottom = 0;
    for (std::size_t y = 0; y < ch; ++y) {
      for (std::uint32_t k = start[y * cw]; k < start[y * cw + left_to + 1]; ++k) left += k_u(order[k]) == umin;
      for (std::uint32_t k = start[y * cw + right_from]; k < start[(y + 1) * cw]; ++k) right += k_u(order[k]) == umax;
    }
    for (std::uint32_t k = start[0]; k < start[(top_to + 1) * cw]; ++k) top += k_v(order[k]) == vmin;
    for (std::uint32_t k = start[bottom_from * cw]; k < start[ch * cw]; ++k) bottom += k_v(order[k]) == vmax;
    const auto full_column = static_cast<double>(vmax - vmin + 1), full_row = static_cast<double>(umax - umin + 1);
    umin -= 2 * left < full_column ? 1 : 0;
    umax += 2 * right < full_column ? 1 : 0;
    vmin -= 2 * top < full_row ? 1 : 0;
    vmax += 2 * bottom < full_row ? 1 : 0;
    // The grid as a camera whose image starts that many pixels earlier (RegridOptions).
    umin -= static_cast<long>(options.pad_left_px);
    vmin -= static_cast<long>(options.pad_top_px);
    return std::array<long, 4>{umin, umax, vmin, vmax};
  };
  auto fits = [&](const std::array<long, 4>& f) {
    const auto w = static_cast<std::size_t>(f[1] - f[0] + 1), h = static_cast<std::size_t>(f[3] - f[2] + 1);
    return w * h <= options.max_pixels && h >= 2 && !(static_cast<double>(n) < kMinFill * static_cast<double>(w * h));
  };
  auto allocate = [&](const std::array<long, 4>& f) {
    const auto w = static_cast<std::size_t>(f[1] - f[0] + 1), h = static_cast<std::size_t>(f[3] - f[2] + 1);
    assign_filled(out.cloud.xyz, 3 * w * h, std::numeric_limits<float>::quiet_NaN());
    assign_filled(out.source, w * h, RegriddedCloud::kHole);
    if (cloud.rgb) assign_filled(out.cloud.rgb, 3 * w * h, std::uint8_t{0});
  };
  // The common case in one pass: if the fit keeps every k of the phase's
  // lattice (fit_axis: not moved, or moved and kept on both axes) and
  // floor_half is round_to_long there (max |x - k| < 0.49), the grid is that of
  // those k, so the points are placed while the fit's sums are taken, into the
  // grid those k give. Otherwise (a distorted lattice, a pitch far off) the
  // grid is made again the long way.
  std::array<long, 4> frame{};
  bool placed = false;
  std::size_t hidden = 0;
  {
    const double lat0[4] = {pitch_a, offset_a, pitch_b, offset_b};
    const double inva = 1.0 / pitch_a, invb = 1.0 / pitch_b;
    auto reach = [](double r0, double r1, double o, double inv) { return std::max(std::abs((r0 - o) * inv), std::abs((r1 - o) * inv)); };
    if (reach(amin, amax, offset_a, inva) < 1048576.0 && reach(bmin, bmax, offset_b, invb) < 1048576.0) {
      auto k_u = [&](std::uint32_t j) { return floor_half((ra[j] - offset_a) * inva); };
      auto k_v = [&](std::uint32_t j) { return floor_half((rb[j] - offset_b) * invb); };
      const std::array<long, 4> f =
          grid_frame(lat0, floor_half((amin - offset_a) * inva), floor_half((amax - offset_a) * inva),
                     floor_half((bmin - offset_b) * invb), floor_half((bmax - offset_b) * invb), k_u, k_v);
      if (fits(f)) {
        allocate(f);
        LatticeSums sums[2];
        double d[2];
        std::vector<std::pair<float, float>> near_far;
        const auto W = static_cast<std::size_t>(f[1] - f[0] + 1);
        if (cloud.rgb)
          place_fused<true>(cloud, ra.get(), rb.get(), idx.get(), n, lat0, f[0], f[2], W, sums, d, near_far, out);
        else
          place_fused<false>(cloud, ra.get(), rb.get(), idx.get(), n, lat0, f[0], f[2], W, sums, d, near_far, out);
        double pa = pitch_a, oa = offset_a, pb = pitch_b, ob = offset_b;
        const auto [moved_a, kept_a] = refit(sums[0], d[0], n, amin, amax, pa, oa);
        const auto [moved_b, kept_b] = refit(sums[1], d[1], n, bmin, bmax, pb, ob);
        if (d[0] < 0.49 && d[1] < 0.49 && (!moved_a || kept_a) && (!moved_b || kept_b)) {
          pitch_a = pa, offset_a = oa, pitch_b = pb, offset_b = ob;
          const double hidden_step = kHiddenSlope * std::sqrt(pitch_a * pitch_b);
          for (const auto& [near, far] : near_far) hidden += far - near > hidden_step * near ? 1 : 0;
          frame = f;
          placed = true;
        }
      }
    }
  }
  const auto ku = scratch<long>(placed ? 0 : n), kv = scratch<long>(placed ? 0 : n);
  if (!placed) {
    fit_axis(ra.get(), n, amin, amax, pitch_a, offset_a, ku.get());
    fit_axis(rb.get(), n, bmin, bmax, pitch_b, offset_b, kv.get());
    const double inv_a = 1.0 / pitch_a, inv_b = 1.0 / pitch_b;
    const double lat[4] = {pitch_a, offset_a, pitch_b, offset_b};
    frame = grid_frame(lat, round_to_long((amin - offset_a) * inv_a), round_to_long((amax - offset_a) * inv_a),
                       round_to_long((bmin - offset_b) * inv_b), round_to_long((bmax - offset_b) * inv_b),
                       [&](std::uint32_t j) { return ku[j]; }, [&](std::uint32_t j) { return kv[j]; });
  }
  const long umin = frame[0], umax = frame[1], vmin = frame[2], vmax = frame[3];
  const auto W = static_cast<std::size_t>(umax - umin + 1), H = static_cast<std::size_t>(vmax - vmin + 1);
  out.stats.width = static_cast<std::uint32_t>(W);
  out.stats.height = static_cast<std::uint32_t>(H);
  out.stats.intrinsics = {1.0 / pitch_a, 1.0 / pitch_b, -offset_a / pitch_a - static_cast<double>(umin),
                          -offset_b / pitch_b - static_cast<double>(vmin)};
  if (W * H > options.max_pixels || H < 2)
    return refuse(std::move(out), "the grid would be " + std::to_string(W) + " x " + std::to_string(H) +
                                      " pixels (at most " + std::to_string(options.max_pixels) + ", at least 2 rows)");
  if (static_cast<double>(n) < kMinFill * static_cast<double>(W * H))
    return refuse(std::move(out), "the grid (" + std::to_string(W) + " x " + std::to_string(H) + ") would hold " +
                                      percent(static_cast<double>(n) / static_cast<double>(W * H)) +
                                      " points per pixel (at least 6.25 %): the points do not form an image");
  out.cloud.width = static_cast<std::uint32_t>(W);
  out.cloud.height = static_cast<std::uint32_t>(H);
  out.cloud.intrinsics = out.stats.intrinsics;
  if (placed) {
    out.stats.hidden = hidden;
  } else {
    allocate(frame);
    const double hidden_step = kHiddenSlope * std::sqrt(pitch_a * pitch_b);
    if (cloud.rgb)
      place_points<true>(cloud, idx.get(), ku.get(), kv.get(), n, umin, vmin, W, hidden_step, out);
    else
      place_points<false>(cloud, idx.get(), ku.get(), kv.get(), n, umin, vmin, W, hidden_step, out);
  }
  const double hidden_share = static_cast<double>(out.stats.hidden) / static_cast<double>(n);
  if (hidden_share > kMaxHiddenShare)
    return refuse(std::move(out), percent(hidden_share) +
                                      " of the points lie behind a nearer surface on their own ray (one viewpoint: < 1 %): "
                                      "not a single view from the origin (merged views, or not the camera frame)");
  out.ok = true;
  out.stats.gridded = true;
  return out;
}

}  // namespace vacgrasp::perception
