// gl_util.h: the small GL toolkit the passes share: the GL 4.3 core header,
// compute programs built from embedded GLSL with #define variants (a compile
// or link failure throws with the info log), owning texture and buffer
// handles, and the per-pass timer.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <chrono>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pond::gl {

const char* embedded_shader(std::string_view name); // embedded_shaders.cpp (generated)
std::string gl_string(GLenum what);
bool has_gl_extension(std::string_view name);

// A compute program: "#version 430", the variant's #defines, common.glsl, then
// passes/<name>.glsl.
class program {
  public:
    program() = default;
    program(std::string_view name, const std::vector<std::string>& defines);
    ~program();
    program(program&& o) noexcept : id_(o.id_) {
        o.id_ = 0;
        for (int i = 0; i < 3; ++i) local_[i] = o.local_[i]; // (was lost: 64x the groups)
    }
    program& operator=(program&& o) noexcept;
    program(const program&) = delete;
    program& operator=(const program&) = delete;

    void use() const { glUseProgram(id_); }
    GLint loc(const char* uniform) const { return glGetUniformLocation(id_, uniform); }
    void set(const char* u, int v) const { glUniform1i(loc(u), v); }
    void set(const char* u, float v) const { glUniform1f(loc(u), v); }
    void set(const char* u, float x, float y) const { glUniform2f(loc(u), x, y); }
    void set(const char* u, float x, float y, float z) const { glUniform3f(loc(u), x, y, z); }
    void set(const char* u, int x, int y) const { glUniform2i(loc(u), x, y); }
    void set_double(const char* u, double v) const { glUniform1d(loc(u), v); }
    void set_double(const char* u, double x, double y, double z) const {
        glUniform3d(loc(u), x, y, z);
    }
    // Dispatches ceil(nx / lx) x ceil(ny / ly) groups of the program's local size.
    void dispatch(int nx, int ny) const;

  private:
    GLuint id_ = 0;
    int local_[3] = {1, 1, 1};
};

// Programs by (name, variant), compiled on first use.
class program_cache {
  public:
    const program& get(const std::string& name, const std::vector<std::string>& defines = {});

  private:
    std::map<std::string, program> programs_;
};

// What owns a GL name: one owner, never copied (the name is deleted once).
class unique_name {
  public:
    unique_name(const unique_name&) = delete;
    unique_name& operator=(const unique_name&) = delete;

  protected:
    unique_name() = default;
    ~unique_name() = default;
};

class texture : unique_name {
  public:
    ~texture() { reset(); }
    // (Re)allocates an n x n texture of `format` (GL_R32F, GL_RGBA32F, GL_RGBA8, ...).
    void ensure(int n, GLenum format);
    void reset();
    GLuint id() const { return id_; }
    int n() const { return n_; }
    GLenum format() const { return format_; }
    void bind_image(GLuint unit, GLenum access) const;
    void bind_sampler(GLuint unit) const;
    void upload_r32f(const float* data) const;

  private:
    GLuint id_ = 0;
    int n_ = 0;
    GLenum format_ = 0;
};

class buffer : unique_name {
  public:
    ~buffer() { reset(); }
    void ensure(std::size_t bytes); // grows only; contents undefined after growth
    void upload(const void* data, std::size_t bytes, GLenum target = GL_SHADER_STORAGE_BUFFER);
    void reset();
    GLuint id() const { return id_; }
    std::size_t bytes() const { return bytes_; }
    void bind(GLenum target, GLuint unit) const { glBindBufferBase(target, unit, id_); }
    void read(void* out, std::size_t bytes) const;
    void swap(buffer& o) noexcept {
        std::swap(id_, o.id_);
        std::swap(bytes_, o.bytes_);
    }

  private:
    GLuint id_ = 0;
    std::size_t bytes_ = 0;
};

// Times passes under their names. With GPU timer queries (hardware) it
// queues GL_TIME_ELAPSED queries and reads them at the end of the frame; on a
// software rasteriser (llvmpipe runs compute dispatches on the CPU) it takes
// the CPU clock around glFinish.
class pass_timer {
  public:
    explicit pass_timer(bool use_queries) : queries_(use_queries) {}
    ~pass_timer();
    void begin(std::string name);
    void end();
    // Every pass timed since the last collect, in order, in ms.
    std::vector<std::pair<std::string, double>> collect();

  private:
    struct entry {
        std::string name;
        GLuint query = 0;
        double ms = 0;
    };
    bool queries_;
    std::vector<entry> entries_;
    std::vector<GLuint> pool_;
    std::chrono::steady_clock::time_point start_;
};

// Throws std::runtime_error naming `what` if GL has recorded an error.
void check_gl(const char* what);

} // namespace pond::gl
