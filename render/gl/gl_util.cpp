// gl_util.cpp: see gl_util.h.
#include "gl_util.h"

#include <stdexcept>

namespace pond::gl {

std::string gl_string(GLenum what) {
    const GLubyte* s = glGetString(what);
    return s ? reinterpret_cast<const char*>(s) : "";
}

bool has_gl_extension(std::string_view name) {
    GLint n = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &n);
    for (GLint i = 0; i < n; ++i) {
        const GLubyte* s = glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i));
        if (s && name == reinterpret_cast<const char*>(s)) return true;
    }
    return false;
}

void check_gl(const char* what) {
    GLenum e = glGetError();
    if (e == GL_NO_ERROR) return;
    char b[16];
    std::snprintf(b, sizeof b, "0x%04x", e);
    throw std::runtime_error(std::string("gl: ") + what + " failed with GL error " + b);
}

namespace {

std::string info_log(GLuint obj, bool is_program) {
    GLint len = 0;
    if (is_program) glGetProgramiv(obj, GL_INFO_LOG_LENGTH, &len);
    else glGetShaderiv(obj, GL_INFO_LOG_LENGTH, &len);
    std::string log(static_cast<std::size_t>(len > 0 ? len : 1), '\0');
    if (is_program) glGetProgramInfoLog(obj, len, nullptr, log.data());
    else glGetShaderInfoLog(obj, len, nullptr, log.data());
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    return log;
}

std::string shader_text(std::string_view name) {
    const char* s = embedded_shader(name);
    if (!s) throw std::runtime_error("gl: no embedded shader '" + std::string(name) + "'");
    return s;
}

} // namespace

program::program(std::string_view name, const std::vector<std::string>& defines) {
    // #extension must precede any code: hoist the pass's own to the top
    // (blanked in place, so line numbers still match the .glsl).
    std::string body = shader_text(name), extensions;
    for (std::size_t at = body.find("#extension"); at != std::string::npos;
         at = body.find("#extension", at)) {
        std::size_t end = body.find('\n', at);
        extensions += body.substr(at, end - at) + "\n";
        body.replace(at, end - at, std::string(end - at, ' '));
    }
    std::string src = "#version 430 core\n" + extensions;
    for (const std::string& d : defines) src += "#define " + d + "\n";
    src += shader_text("common");
    src += "#line 1 1\n"; // source string 1 = the pass, so log lines match its .glsl
    src += body;

    std::string variant;
    for (const std::string& d : defines) variant += (variant.empty() ? "" : "+") + d;
    std::string label = std::string(name) + (variant.empty() ? "" : " [" + variant + "]");

    GLuint sh = glCreateShader(GL_COMPUTE_SHADER);
    const char* text = src.c_str();
    glShaderSource(sh, 1, &text, nullptr);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        std::string log = info_log(sh, false);
        glDeleteShader(sh);
        throw std::runtime_error("gl: shader " + label + " does not compile:\n" + log);
    }
    id_ = glCreateProgram();
    glAttachShader(id_, sh);
    glLinkProgram(id_);
    glDeleteShader(sh);
    glGetProgramiv(id_, GL_LINK_STATUS, &ok);
    if (!ok) {
        std::string log = info_log(id_, true);
        glDeleteProgram(id_);
        id_ = 0;
        throw std::runtime_error("gl: program " + label + " does not link:\n" + log);
    }
    glGetProgramiv(id_, GL_COMPUTE_WORK_GROUP_SIZE, local_);
}

program::~program() {
    if (id_) glDeleteProgram(id_);
}

program& program::operator=(program&& o) noexcept {
    if (this != &o) {
        if (id_) glDeleteProgram(id_);
        id_ = o.id_;
        o.id_ = 0;
        for (int i = 0; i < 3; ++i) local_[i] = o.local_[i];
    }
    return *this;
}

void program::dispatch(int nx, int ny) const {
    GLuint gx = static_cast<GLuint>((nx + local_[0] - 1) / local_[0]);
    GLuint gy = static_cast<GLuint>((ny + local_[1] - 1) / local_[1]);
    if (gx && gy) glDispatchCompute(gx, gy, 1);
}

const program& program_cache::get(const std::string& name,
                                  const std::vector<std::string>& defines) {
    std::string key = name;
    for (const std::string& d : defines) key += "|" + d;
    auto it = programs_.find(key);
    if (it == programs_.end()) it = programs_.emplace(key, program(name, defines)).first;
    return it->second;
}

void texture::ensure(int n, GLenum format) {
    if (id_ && n == n_ && format == format_) return;
    reset();
    glGenTextures(1, &id_);
    glBindTexture(GL_TEXTURE_2D, id_);
    glTexStorage2D(GL_TEXTURE_2D, 1, format, n, n);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    n_ = n;
    format_ = format;
    check_gl("texture allocation");
}

void texture::reset() {
    if (id_) glDeleteTextures(1, &id_);
    id_ = 0;
    n_ = 0;
    format_ = 0;
}

void texture::bind_image(GLuint unit, GLenum access) const {
    glBindImageTexture(unit, id_, 0, GL_FALSE, 0, access, format_);
}

void texture::bind_sampler(GLuint unit) const {
    glActiveTexture(GL_TEXTURE0 + unit);
    glBindTexture(GL_TEXTURE_2D, id_);
}

void texture::upload_r32f(const float* data) const {
    glBindTexture(GL_TEXTURE_2D, id_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, n_, n_, GL_RED, GL_FLOAT, data);
}

void buffer::ensure(std::size_t bytes) {
    if (bytes <= bytes_ && id_) return;
    if (!id_) glGenBuffers(1, &id_);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, id_);
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr,
                 GL_DYNAMIC_DRAW);
    bytes_ = bytes;
    check_gl("buffer allocation");
}

void buffer::upload(const void* data, std::size_t bytes, GLenum target) {
    ensure(bytes == 0 ? 16 : bytes);
    if (bytes == 0) return;
    glBindBuffer(target, id_);
    glBufferSubData(target, 0, static_cast<GLsizeiptr>(bytes), data);
}

void buffer::read(void* out, std::size_t bytes) const {
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, id_);
    glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(bytes), out);
}

void buffer::reset() {
    if (id_) glDeleteBuffers(1, &id_);
    id_ = 0;
    bytes_ = 0;
}

pass_timer::~pass_timer() {
    for (const entry& e : entries_)
        if (e.query) pool_.push_back(e.query);
    if (!pool_.empty()) glDeleteQueries(static_cast<GLsizei>(pool_.size()), pool_.data());
}

void pass_timer::begin(std::string name) {
    entry e;
    e.name = std::move(name);
    if (queries_) {
        if (pool_.empty()) {
            GLuint q = 0;
            glGenQueries(1, &q);
            pool_.push_back(q);
        }
        e.query = pool_.back();
        pool_.pop_back();
        glBeginQuery(GL_TIME_ELAPSED, e.query);
    } else {
        glFinish(); // what came before is not this pass's time
        start_ = std::chrono::steady_clock::now();
    }
    entries_.push_back(std::move(e));
}

void pass_timer::end() {
    if (queries_) {
        glEndQuery(GL_TIME_ELAPSED);
    } else {
        glFinish();
        entries_.back().ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
                .count();
    }
}

std::vector<std::pair<std::string, double>> pass_timer::collect() {
    std::vector<std::pair<std::string, double>> out;
    for (entry& e : entries_) {
        if (e.query) {
            GLuint64 ns = 0;
            glGetQueryObjectui64v(e.query, GL_QUERY_RESULT, &ns);
            e.ms = static_cast<double>(ns) * 1e-6;
            pool_.push_back(e.query);
        }
        out.emplace_back(std::move(e.name), e.ms);
    }
    entries_.clear();
    return out;
}

} // namespace pond::gl
