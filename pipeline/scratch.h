// Reusable per-draw storage. A draw's intermediate arrays (shaded vertices, set-up
// primitives) live in byte buffers owned by the Pipeline and kept across draws, so a frame
// of many draws allocates (and page-faults) only while it grows past its previous peak.
#pragma once

#include <cstddef>
#include <cstring>
#include <type_traits>
#include <vector>

namespace penumbra {

using ScratchStore = std::vector<std::byte>;

// A push-back array of trivially copyable T over a ScratchStore it does not own.
template <class T>
class ScratchVector {
  static_assert(std::is_trivially_copyable_v<T>, "scratch arrays hold trivially copyable records");

 public:
  ScratchVector() = default;
  explicit ScratchVector(ScratchStore& store) : store_(&store) {}

  void push_back(const T& v) {
    if ((n_ + 1) * sizeof(T) > store_->size()) grow(n_ + 1);
    std::memcpy(store_->data() + n_ * sizeof(T), &v, sizeof(T));
    ++n_;
  }
  // Sets the size to n without initializing (callers overwrite every element).
  void resize_uninitialized(std::size_t n) {
    if (n * sizeof(T) > store_->size()) grow(n);
    n_ = n;
  }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  T* data() { return reinterpret_cast<T*>(store_->data()); }
  const T* data() const { return reinterpret_cast<const T*>(store_->data()); }
  T& operator[](std::size_t i) { return data()[i]; }
  const T& operator[](std::size_t i) const { return data()[i]; }

 private:
  void grow(std::size_t need) {
    std::size_t cap = store_->size() / sizeof(T);
    cap = cap < 64 ? 64 : cap;
    while (cap < need) cap *= 2;
    store_->resize(cap * sizeof(T));
  }

  ScratchStore* store_ = nullptr;
  std::size_t n_ = 0;
};

}  // namespace penumbra
