#include "sim/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace sdslam {

namespace {

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_proj;
out vec3 v_pos;
out vec3 v_nrm;
out vec2 v_uv;
void main() {
  v_pos = a_pos;
  v_nrm = a_nrm;
  v_uv = a_uv;
  gl_Position = u_proj * vec4(a_pos, 1.0);
}
)";

const char* kColorShader = R"(#version 330 core
in vec3 v_pos;
in vec3 v_nrm;
in vec2 v_uv;
uniform sampler2D u_tex;
uniform int u_use_tex;
uniform vec3 u_color;
uniform float u_specular;
uniform float u_shininess;
uniform vec3 u_light_pos;
uniform float u_light_intensity;
uniform float u_ref_dist;
uniform float u_spot_exp;
uniform float u_ambient;
uniform float u_vignetting;
uniform vec2 u_center;
uniform float u_corner;
layout(location = 0) out vec4 o_color;
void main() {
  vec3 albedo = (u_use_tex != 0) ? texture(u_tex, v_uv).rgb : u_color;
  vec3 n = normalize(v_nrm);
  vec3 view = normalize(-v_pos);
  if (dot(n, view) < 0.0) n = -n;  // two-sided
  vec3 L = u_light_pos - v_pos;
  float d = length(L);
  vec3 l = L / d;
  // spot: the angle between the light's axis (+z) and the ray to the point
  float spot = pow(max(-l.z, 0.0), u_spot_exp);
  float E = u_light_intensity * spot * (u_ref_dist * u_ref_dist) / (d * d);
  float diffuse = max(dot(n, l), 0.0);
  vec3 h = normalize(l + view);
  float spec = (diffuse > 0.0) ? u_specular * pow(max(dot(n, h), 0.0), u_shininess) : 0.0;
  vec3 c = albedo * (u_ambient + E * diffuse) + vec3(E * spec);
  vec2 r = (gl_FragCoord.xy - u_center) / u_corner;
  c *= 1.0 - u_vignetting * dot(r, r);
  o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
)";

const char* kTruthShader = R"(#version 330 core
in vec3 v_pos;
in vec3 v_nrm;
in vec2 v_uv;
uniform float u_is_tool;
layout(location = 0) out float o_depth;
layout(location = 1) out vec4 o_mask;
void main() {
  o_depth = v_pos.z;
  o_mask = vec4(u_is_tool, 0.0, 0.0, 1.0);
}
)";

GLuint Compile(GLenum type, const char* src, std::string* log) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buf[4096];
    glGetShaderInfoLog(s, sizeof(buf), nullptr, buf);
    *log += buf;
  }
  return s;
}

GLuint Link(const char* vs, const char* fs, std::string* log) {
  GLuint p = glCreateProgram();
  GLuint v = Compile(GL_VERTEX_SHADER, vs, log), f = Compile(GL_FRAGMENT_SHADER, fs, log);
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char buf[4096];
    glGetProgramInfoLog(p, sizeof(buf), nullptr, buf);
    *log += buf;
  }
  glDeleteShader(v);
  glDeleteShader(f);
  return ok ? p : 0;
}

}  // namespace

struct OffscreenRenderer::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> dummy;  // OSMesa's default framebuffer (unused: we draw into FBOs)
  Camera camera;
  int samples = 0;
  float proj[16];
  GLuint color_prog = 0, truth_prog = 0;
  GLuint vao = 0, vbo_pos = 0, vbo_nrm = 0, vbo_uv = 0, ibo = 0;
  GLuint ms_fbo = 0, ms_color = 0, ms_depth = 0;
  GLuint resolve_fbo = 0, resolve_color = 0;
  GLuint truth_fbo = 0, truth_depth_rb = 0, truth_z = 0, truth_mask = 0;
  std::vector<GLuint> textures;

  void MakeCurrent() { OSMesaMakeCurrent(ctx, dummy.data(), GL_UNSIGNED_BYTE, 1, 1); }

  void Upload(const DrawItem& it) {
    glBindBuffer(GL_ARRAY_BUFFER, vbo_pos);
    glBufferData(GL_ARRAY_BUFFER, it.num_vertices * 3 * sizeof(float), it.positions,
                 GL_STREAM_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_nrm);
    glBufferData(GL_ARRAY_BUFFER, it.num_vertices * 3 * sizeof(float), it.normals, GL_STREAM_DRAW);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(1);
    if (it.uvs) {
      glBindBuffer(GL_ARRAY_BUFFER, vbo_uv);
      glBufferData(GL_ARRAY_BUFFER, it.num_vertices * 2 * sizeof(float), it.uvs, GL_STREAM_DRAW);
      glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
      glEnableVertexAttribArray(2);
    } else {
      glDisableVertexAttribArray(2);
      glVertexAttrib2f(2, 0.f, 0.f);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, it.num_triangles * 3 * sizeof(uint32_t), it.indices,
                 GL_STREAM_DRAW);
  }
};

OffscreenRenderer::OffscreenRenderer() : impl_(std::make_unique<Impl>()) {}

OffscreenRenderer::~OffscreenRenderer() {
  if (impl_->ctx) {
    impl_->MakeCurrent();
    glDeleteTextures(static_cast<GLsizei>(impl_->textures.size()), impl_->textures.data());
    OSMesaDestroyContext(impl_->ctx);
  }
}

int OffscreenRenderer::msaa_samples() const { return impl_->samples; }

Status OffscreenRenderer::Init(const Camera& cam, int msaa, float near_m, float far_m) {
  Impl& m = *impl_;
  m.camera = cam;
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  m.ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!m.ctx)
    return Status::Error(
        "OSMesa: cannot create an OpenGL 3.3 core context (is libosmesa6 installed?)");
  m.dummy.assign(4, 0);
  if (!OSMesaMakeCurrent(m.ctx, m.dummy.data(), GL_UNSIGNED_BYTE, 1, 1))
    return Status::Error("OSMesa: OSMesaMakeCurrent failed");
  std::string log;
  m.color_prog = Link(kVertexShader, kColorShader, &log);
  m.truth_prog = Link(kVertexShader, kTruthShader, &log);
  if (!m.color_prog || !m.truth_prog) return Status::Error("OpenGL shader build failed: " + log);

  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  m.samples = std::max(1, std::min(msaa, static_cast<int>(max_samples)));
  const int W = cam.width, H = cam.height;
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (W > max_size || H > max_size)
    return Status::Error("image size " + std::to_string(W) + "x" + std::to_string(H) +
                         " exceeds the renderer's limit " + std::to_string(max_size));

  // Colour: multisampled RGBA8 + depth, resolved into a single-sample RGBA8.
  glGenFramebuffers(1, &m.ms_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.ms_fbo);
  glGenRenderbuffers(1, &m.ms_color);
  glBindRenderbuffer(GL_RENDERBUFFER, m.ms_color);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, m.samples, GL_RGBA8, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.ms_color);
  glGenRenderbuffers(1, &m.ms_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, m.ms_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, m.samples, GL_DEPTH_COMPONENT32F, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.ms_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return Status::Error("OpenGL: multisampled framebuffer incomplete");

  glGenFramebuffers(1, &m.resolve_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.resolve_fbo);
  glGenRenderbuffers(1, &m.resolve_color);
  glBindRenderbuffer(GL_RENDERBUFFER, m.resolve_color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.resolve_color);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return Status::Error("OpenGL: resolve framebuffer incomplete");

  // Ground truth: R32F z + RGBA8 mask + depth buffer, one sample per pixel (exact values).
  glGenFramebuffers(1, &m.truth_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.truth_fbo);
  glGenRenderbuffers(1, &m.truth_z);
  glBindRenderbuffer(GL_RENDERBUFFER, m.truth_z);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_R32F, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.truth_z);
  glGenRenderbuffers(1, &m.truth_mask);
  glBindRenderbuffer(GL_RENDERBUFFER, m.truth_mask);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, m.truth_mask);
  glGenRenderbuffers(1, &m.truth_depth_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, m.truth_depth_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.truth_depth_rb);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return Status::Error("OpenGL: ground-truth framebuffer incomplete");

  glGenVertexArrays(1, &m.vao);
  glBindVertexArray(m.vao);
  glGenBuffers(1, &m.vbo_pos);
  glGenBuffers(1, &m.vbo_nrm);
  glGenBuffers(1, &m.vbo_uv);
  glGenBuffers(1, &m.ibo);

  // Projection (column-major) from intrinsics, pixel centres at integer coordinates and
  // image row 0 at window row 0, so glReadPixels returns rows top-down:
  //   x_ndc = (2 fx X/Z + 2 cx + 1)/W - 1,  y_ndc = (2 fy Y/Z + 2 cy + 1)/H - 1.
  const float n = near_m, f = far_m;
  float* P = m.proj;
  for (int i = 0; i < 16; ++i) P[i] = 0;
  P[0] = static_cast<float>(2 * cam.fx / W);
  P[8] = static_cast<float>((2 * cam.cx + 1) / W - 1);
  P[5] = static_cast<float>(2 * cam.fy / H);
  P[9] = static_cast<float>((2 * cam.cy + 1) / H - 1);
  P[10] = (f + n) / (f - n);
  P[14] = -2 * f * n / (f - n);
  P[11] = 1;
  glViewport(0, 0, W, H);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  if (glGetError() != GL_NO_ERROR) return Status::Error("OpenGL: error during renderer set-up");
  return Status::Ok();
}

int OffscreenRenderer::AddTexture(const cv::Mat& bgr) {
  Impl& m = *impl_;
  m.MakeCurrent();
  SDSLAM_CHECK(bgr.type() == CV_8UC3 && bgr.isContinuous());
  GLuint tex;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // BGR bytes uploaded as RGB: the shader works in BGR order and so does the read-back.
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, bgr.cols, bgr.rows, 0, GL_RGB, GL_UNSIGNED_BYTE,
               bgr.data);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  // Trilinear only: llvmpipe's anisotropic filtering doubles the frame time (measured:
  // 30 ms -> 54 ms for the 640x480 mandala frame) for little gain at these viewing angles.
  m.textures.push_back(tex);
  return static_cast<int>(m.textures.size()) - 1;
}

void OffscreenRenderer::Render(const std::vector<DrawItem>& items, const CameraLight& light,
                               float vignetting, RenderOutput* out) {
  Impl& m = *impl_;
  m.MakeCurrent();
  const int W = m.camera.width, H = m.camera.height;
  glBindVertexArray(m.vao);

  // Colour pass.
  glBindFramebuffer(GL_FRAMEBUFFER, m.ms_fbo);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(m.color_prog);
  glUniformMatrix4fv(glGetUniformLocation(m.color_prog, "u_proj"), 1, GL_FALSE, m.proj);
  glUniform3f(glGetUniformLocation(m.color_prog, "u_light_pos"), light.position_in_cam.x(),
              light.position_in_cam.y(), light.position_in_cam.z());
  glUniform1f(glGetUniformLocation(m.color_prog, "u_light_intensity"), light.intensity);
  glUniform1f(glGetUniformLocation(m.color_prog, "u_ref_dist"), light.reference_distance);
  glUniform1f(glGetUniformLocation(m.color_prog, "u_spot_exp"), light.spot_exponent);
  glUniform1f(glGetUniformLocation(m.color_prog, "u_ambient"), light.ambient);
  glUniform1f(glGetUniformLocation(m.color_prog, "u_vignetting"), vignetting);
  // gl_FragCoord is at pixel centres (i + 0.5); the optical centre is at (cx + 0.5, cy + 0.5).
  glUniform2f(glGetUniformLocation(m.color_prog, "u_center"), static_cast<float>(m.camera.cx + 0.5),
              static_cast<float>(m.camera.cy + 0.5));
  glUniform1f(glGetUniformLocation(m.color_prog, "u_corner"),
              0.5f * std::sqrt(float(W * W + H * H)));
  glUniform1i(glGetUniformLocation(m.color_prog, "u_tex"), 0);
  for (const DrawItem& it : items) {
    m.Upload(it);
    const bool tex = it.material.texture >= 0 && it.uvs;
    glUniform1i(glGetUniformLocation(m.color_prog, "u_use_tex"), tex ? 1 : 0);
    if (tex) {
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, m.textures.at(it.material.texture));
    }
    glUniform3f(glGetUniformLocation(m.color_prog, "u_color"), it.material.color.x(),
                it.material.color.y(), it.material.color.z());
    glUniform1f(glGetUniformLocation(m.color_prog, "u_specular"), it.material.specular);
    glUniform1f(glGetUniformLocation(m.color_prog, "u_shininess"), it.material.shininess);
    glDrawElements(GL_TRIANGLES, it.num_triangles * 3, GL_UNSIGNED_INT, nullptr);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.ms_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.resolve_fbo);
  glBlitFramebuffer(0, 0, W, H, 0, 0, W, H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.resolve_fbo);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  cv::Mat rgba(H, W, CV_8UC4);
  glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);

  // Ground-truth pass: exact z and tool mask.
  glBindFramebuffer(GL_FRAMEBUFFER, m.truth_fbo);
  const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, bufs);
  const GLfloat zero[4] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, zero);
  glClearBufferfv(GL_COLOR, 1, zero);
  glClear(GL_DEPTH_BUFFER_BIT);
  glUseProgram(m.truth_prog);
  glUniformMatrix4fv(glGetUniformLocation(m.truth_prog, "u_proj"), 1, GL_FALSE, m.proj);
  for (const DrawItem& it : items) {
    m.Upload(it);
    glUniform1f(glGetUniformLocation(m.truth_prog, "u_is_tool"), it.material.is_tool ? 1.0f : 0.0f);
    glDrawElements(GL_TRIANGLES, it.num_triangles * 3, GL_UNSIGNED_INT, nullptr);
  }
  out->depth.create(H, W, CV_32FC1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, W, H, GL_RED, GL_FLOAT, out->depth.data);
  cv::Mat mask_rgba(H, W, CV_8UC4);
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, mask_rgba.data);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);

  out->bgr.create(H, W, CV_8UC3);
  out->mask.create(H, W, CV_8UC1);
  const int from_to_bgr[] = {0, 0, 1, 1, 2, 2};
  cv::mixChannels(&rgba, 1, &out->bgr, 1, from_to_bgr, 3);
  const int from_to_mask[] = {0, 0};
  cv::mixChannels(&mask_rgba, 1, &out->mask, 1, from_to_mask, 1);
}

}  // namespace sdslam
