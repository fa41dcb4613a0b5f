#include "max_pool3d.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>
#include <torch/autograd.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <vector>

namespace apnav::learning {
namespace {

struct Window {
  int first, last;  // the valid cells [first, last) of output o's window along one axis
};
inline Window window(int o, int size, int kernel, int stride, int padding) {
  const int start = o * stride - padding;
  return {std::max(start, 0), std::min(start + kernel, size)};
}

// LibTorch scans each window in (d, h, w) order, that is by increasing flat index, and keeps the
// first maximum. So its choice is the largest value, among equal values the smallest index: one
// total order, under which the maximum of a window is the same whatever order the axes are reduced
// in. Each pass reduces the outermost axis of its input over rows of `inner` contiguous values
// (vector compares and blends where the CPU has AVX2; exact in every version, nothing is rounded).
inline void max_of_rows_body(const float* __restrict rows, const std::int32_t* __restrict rows_index, Window w,
                             int inner, float* __restrict best, std::int32_t* __restrict best_index) {
  std::copy_n(rows + static_cast<std::ptrdiff_t>(w.first) * inner, inner, best);
  std::copy_n(rows_index + static_cast<std::ptrdiff_t>(w.first) * inner, inner, best_index);
  for (int r = w.first + 1; r < w.last; ++r) {
    const float* __restrict row = rows + static_cast<std::ptrdiff_t>(r) * inner;
    const std::int32_t* __restrict row_index = rows_index + static_cast<std::ptrdiff_t>(r) * inner;
    for (int i = 0; i < inner; ++i) {
      const float v = row[i], b = best[i];
      const std::int32_t vi = row_index[i], bi = best_index[i];
      const bool take = v > b || (v == b && vi < bi);
      best[i] = take ? v : b;
      best_index[i] = take ? vi : bi;
    }
  }
}
__attribute__((target_clones("avx2", "default"))) void max_of_rows(const float* rows, const std::int32_t* rows_index,
                                                                   Window w, int inner, float* best,
                                                                   std::int32_t* best_index) {
  max_of_rows_body(rows, rows_index, w, inner, best, best_index);
}

struct PlaneScratch {
  std::vector<std::int32_t> cell_index;   // 0, 1, ... : the input's own flat indices
  std::vector<float> d, h;                // after the d pass [OD][H][W], after the h pass [OD][OH][W]
  std::vector<std::int32_t> d_index, h_index;
};

// The d pass (rows of H * W), the h pass (rows of W within each od), then the w pass along the
// contiguous axis, on the smallest of the three arrays.
void pool_plane(const float* in, int D, int H, int W, int OD, int OH, int OW, int kernel, int stride, int padding,
                PlaneScratch& s, float* out, std::int64_t* out_index) {
  const int slab = H * W;
  for (int od = 0; od < OD; ++od)
    max_of_rows(in, s.cell_index.data(), window(od, D, kernel, stride, padding), slab,
                s.d.data() + static_cast<std::ptrdiff_t>(od) * slab, s.d_index.data() + static_cast<std::ptrdiff_t>(od) * slab);
  for (int od = 0; od < OD; ++od)
    for (int oh = 0; oh < OH; ++oh) {
      const std::ptrdiff_t from = static_cast<std::ptrdiff_t>(od) * slab, to = (static_cast<std::ptrdiff_t>(od) * OH + oh) * W;
      max_of_rows(s.d.data() + from, s.d_index.data() + from, window(oh, H, kernel, stride, padding), W, s.h.data() + to,
                  s.h_index.data() + to);
    }
  for (int r = 0; r < OD * OH; ++r) {
    const float* row = s.h.data() + static_cast<std::ptrdiff_t>(r) * W;
    const std::int32_t* row_index = s.h_index.data() + static_cast<std::ptrdiff_t>(r) * W;
    for (int o = 0; o < OW; ++o) {
      const Window w = window(o, W, kernel, stride, padding);
      float b = row[w.first];
      std::int32_t bi = row_index[w.first];
      for (int c = w.first + 1; c < w.last; ++c)
        if (row[c] > b || (row[c] == b && row_index[c] < bi)) {
          b = row[c];
          bi = row_index[c];
        }
      out[static_cast<std::ptrdiff_t>(r) * OW + o] = b;
      out_index[static_cast<std::ptrdiff_t>(r) * OW + o] = bi;
    }
  }
}

// A plane with a NaN: LibTorch's own scan (a NaN replaces the running maximum, so the last NaN of
// a window wins, which the order above does not express).
void pool_plane_with_nan(const float* in, int D, int H, int W, int OD, int OH, int OW, int kernel, int stride,
                         int padding, float* out, std::int64_t* out_index) {
  for (int od = 0; od < OD; ++od)
    for (int oh = 0; oh < OH; ++oh)
      for (int ow = 0; ow < OW; ++ow) {
        const Window wd = window(od, D, kernel, stride, padding), wh = window(oh, H, kernel, stride, padding),
                     ww = window(ow, W, kernel, stride, padding);
        float b = -std::numeric_limits<float>::infinity();
        std::int32_t bi = (wd.first * H + wh.first) * W + ww.first;
        for (int d = wd.first; d < wd.last; ++d)
          for (int h = wh.first; h < wh.last; ++h)
            for (int w = ww.first; w < ww.last; ++w) {
              const std::int32_t i = (d * H + h) * W + w;
              if (in[i] > b || in[i] != in[i]) {
                b = in[i];
                bi = i;
              }
            }
        const std::ptrdiff_t o = (static_cast<std::ptrdiff_t>(od) * OH + oh) * OW + ow;
        out[o] = b;
        out_index[o] = bi;
      }
}

struct MaxPool3dFunction : torch::autograd::Function<MaxPool3dFunction> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, std::int64_t kernel,
                               std::int64_t stride, std::int64_t padding) {
    auto [out, index] = max_pool3d_with_indices(x, static_cast<int>(kernel), static_cast<int>(stride), static_cast<int>(padding));
    ctx->save_for_backward({x, index});
    ctx->saved_data["kernel"] = kernel;
    ctx->saved_data["stride"] = stride;
    ctx->saved_data["padding"] = padding;
    return out;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx, torch::autograd::variable_list grad) {
    const auto saved = ctx->get_saved_variables();
    const std::int64_t k = ctx->saved_data["kernel"].toInt(), s = ctx->saved_data["stride"].toInt(),
                       p = ctx->saved_data["padding"].toInt();
    auto g = at::max_pool3d_with_indices_backward(grad[0], saved[0], {k, k, k}, {s, s, s}, {p, p, p}, {1, 1, 1},
                                                  /*ceil_mode=*/false, saved[1]);
    return {g, torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

std::pair<torch::Tensor, torch::Tensor> max_pool3d_with_indices(const torch::Tensor& x, int kernel, int stride, int padding) {
  RECORD_FUNCTION("apnav::max_pool3d", std::vector<c10::IValue>{x});  // named in LibTorch's profiles (--profile-learn)
  TORCH_CHECK(x.dim() == 5 && x.scalar_type() == torch::kFloat, "max_pool3d: a float [N, C, D, H, W] tensor expected");
  TORCH_CHECK(kernel >= 1 && stride >= 1 && padding >= 0 && padding <= kernel / 2,
              "max_pool3d: kernel >= 1, stride >= 1 and 0 <= padding <= kernel / 2 expected");
  const auto in = x.contiguous();
  const int D = static_cast<int>(in.size(2)), H = static_cast<int>(in.size(3)), W = static_cast<int>(in.size(4));
  auto size = [&](int n) { return (n + 2 * padding - kernel) / stride + 1; };
  const int OD = size(D), OH = size(H), OW = size(W);
  TORCH_CHECK(OD > 0 && OH > 0 && OW > 0, "max_pool3d: the input is smaller than the kernel");
  TORCH_CHECK(static_cast<std::int64_t>(D) * H * W < std::numeric_limits<std::int32_t>::max(), "max_pool3d: planes too large");
  const std::int64_t planes = in.size(0) * in.size(1);
  auto out = torch::empty({in.size(0), in.size(1), OD, OH, OW});
  auto index = torch::empty({in.size(0), in.size(1), OD, OH, OW}, torch::kLong);
  const float* src = in.data_ptr<float>();
  float* dst = out.data_ptr<float>();
  std::int64_t* dst_index = index.data_ptr<std::int64_t>();
  const std::int64_t in_plane = static_cast<std::int64_t>(D) * H * W, out_plane = static_cast<std::int64_t>(OD) * OH * OW;
  at::parallel_for(0, planes, 1, [&](std::int64_t first, std::int64_t last) {
    PlaneScratch s;
    s.cell_index.resize(static_cast<std::size_t>(in_plane));
    std::iota(s.cell_index.begin(), s.cell_index.end(), 0);
    s.d.resize(static_cast<std::size_t>(OD) * H * W);
    s.d_index.resize(s.d.size());
    s.h.resize(static_cast<std::size_t>(OD) * OH * W);
    s.h_index.resize(s.h.size());
    for (std::int64_t plane = first; plane < last; ++plane) {
      const float* in_p = src + plane * in_plane;
      float* out_p = dst + plane * out_plane;
      std::int64_t* index_p = dst_index + plane * out_plane;
      bool nan = false;
      for (std::int64_t i = 0; i < in_plane; ++i) nan |= in_p[i] != in_p[i];
      if (nan)
        pool_plane_with_nan(in_p, D, H, W, OD, OH, OW, kernel, stride, padding, out_p, index_p);
      else
        pool_plane(in_p, D, H, W, OD, OH, OW, kernel, stride, padding, s, out_p, index_p);
    }
  });
  return {out, index};
}

torch::Tensor max_pool3d(const torch::Tensor& x, int kernel, int stride, int padding) {
  return MaxPool3dFunction::apply(x, kernel, stride, padding);
}

}  // namespace apnav::learning
