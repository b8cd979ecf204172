// The scene layer's error: one message "FILE: OBJECT_PATH: problem" (design contract 5), so a
// refusal names the file, the glTF object (e.g. meshes[0].primitives[1].indices) and the fault.
#pragma once

#include <stdexcept>
#include <string>

namespace penumbra::scene {

class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, std::string object_path, std::string problem)
      : std::runtime_error(compose(file, object_path, problem)),
        file_(std::move(file)),
        object_path_(std::move(object_path)),
        problem_(std::move(problem)) {}

  const std::string& file() const { return file_; }
  const std::string& object_path() const { return object_path_; }
  const std::string& problem() const { return problem_; }

 private:
  static std::string compose(const std::string& f, const std::string& o, const std::string& p) {
    std::string s = f;
    if (!o.empty()) s += (s.empty() ? "" : ": ") + o;
    return s + (s.empty() ? "" : ": ") + p;
  }
  std::string file_, object_path_, problem_;
};

}  // namespace penumbra::scene
