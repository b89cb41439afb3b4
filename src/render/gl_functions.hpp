#pragma once
// Internal: GL entry points loaded through OSMesaGetProcAddress (no GLEW/GLAD). Prototypes are
// declared only to name the pointer types; calls go through the table.
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/osmesa.h>
#include <GL/glext.h>

namespace flockbox::render {

#define FLOCKBOX_GL_FUNCTIONS(X)                                                                   \
  X(glCreateShader) X(glShaderSource) X(glCompileShader) X(glGetShaderiv) X(glGetShaderInfoLog)    \
  X(glCreateProgram) X(glAttachShader) X(glLinkProgram) X(glGetProgramiv) X(glGetProgramInfoLog)   \
  X(glDeleteShader) X(glDeleteProgram) X(glUseProgram) X(glGetUniformLocation) X(glUniform2f)      \
  X(glUniform1i) X(glBindAttribLocation) X(glGenVertexArrays) X(glBindVertexArray)                 \
  X(glDeleteVertexArrays) X(glGenBuffers) X(glBindBuffer) X(glBufferData) X(glDeleteBuffers)       \
  X(glEnableVertexAttribArray) X(glVertexAttribPointer) X(glVertexAttribDivisor)                   \
  X(glDrawArraysInstanced) X(glDrawArrays) X(glGenTextures) X(glBindTexture) X(glTexImage2D)       \
  X(glTexSubImage2D) X(glTexParameteri) X(glDeleteTextures) X(glActiveTexture) X(glPixelStorei)    \
  X(glViewport) X(glClearColor) X(glClear) X(glEnable) X(glDisable) X(glBlendFuncSeparate)         \
  X(glScissor) X(glReadPixels) X(glFinish) X(glGetError) X(glGetString) X(glMapBufferRange) X(glUnmapBuffer)

struct GlFns {
#define FLOCKBOX_GL_MEMBER(name) decltype(&::name) name = nullptr;
  FLOCKBOX_GL_FUNCTIONS(FLOCKBOX_GL_MEMBER)
#undef FLOCKBOX_GL_MEMBER
};

}  // namespace flockbox::render
