#include "render/overlay.hpp"

#include <filesystem>
#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include "render/offscreen_gl.hpp"

namespace efgsim::render {
namespace {

const char* kFonts[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                        "/usr/share/fonts/TTF/DejaVuSans.ttf"};

ImVec4 toIm(Color c) { return {c.r, c.g, c.b, c.a}; }

}  // namespace

Overlay::Overlay(int width, int height, float fps) : w_(width), h_(height), dt_(1.0f / fps) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.LogFilename = nullptr;
  io.DisplaySize = ImVec2(static_cast<float>(w_), static_cast<float>(h_));
  const float size = 15.0f * static_cast<float>(h_) / 720.0f + 3.0f;
  ImFont* font = nullptr;
  for (const char* f : kFonts)
    if (std::filesystem::exists(f)) font = io.Fonts->AddFontFromFileTTF(f, size);
  if (!font) io.Fonts->AddFontDefault();
  ImGui::StyleColorsLight();
  if (!ImGui_ImplOpenGL3_Init("#version 330"))
    throw RenderError("the Dear ImGui OpenGL 3 backend did not initialise");
}

Overlay::~Overlay() {
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext();
}

void Overlay::draw(const OverlayData& d, bool panel) {
  ImGuiIO& io = ImGui::GetIO();
  io.DeltaTime = dt_;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar;
  const float s = static_cast<float>(h_) / 720.0f;
  // Time label and legend, top right.
  ImGui::SetNextWindowPos(ImVec2(w_ - 230.0f * s, 10.0f * s));
  ImGui::SetNextWindowSize(ImVec2(220.0f * s, (48.0f + 22.0f * d.legend.size()) * s));
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("legend", nullptr, fixed);
  ImGui::Text("t = %.3f", d.t);
  for (const auto& [name, c] : d.legend) {
    const float side = ImGui::GetTextLineHeight();
    ImGui::ColorButton(("##" + name).c_str(), toIm(c),
                       ImGuiColorEditFlags_NoTooltip | ImGuiColorEditFlags_NoBorder, ImVec2(side, side));
    ImGui::SameLine();
    ImGui::Text("beam %s", name.c_str());
  }
  ImGui::End();
  if (panel) {
    ImGui::SetNextWindowPos(ImVec2(10.0f * s, 10.0f * s));
    ImGui::SetNextWindowSize(ImVec2(330.0f * s, (250.0f + 20.0f * d.jointLines.size()) * s));
    ImGui::SetNextWindowBgAlpha(0.8f);
    ImGui::Begin("state", nullptr, fixed);
    ImGui::Text("t = %.4f   step %ld", d.t, d.step);
    ImGui::Text("E_kin    %12.5g", d.kinetic);
    ImGui::Text("E_strain %12.5g", d.strain);
    ImGui::Text("E_stop   %12.5g", d.stop);
    ImGui::Text("W_ext    %12.5g", d.work);
    ImGui::Text("E_total  %12.5g  (drift %.2e)", d.total, d.drift);
    for (const auto& j : d.jointLines) ImGui::TextUnformatted(j.c_str());
    if (!d.energyHistory.empty())
      ImGui::PlotLines("##energy", d.energyHistory.data(), static_cast<int>(d.energyHistory.size()), 0,
                       "E_kin + E_strain + E_stop", FLT_MAX, FLT_MAX, ImVec2(310.0f * s, 80.0f * s));
    if (!d.caption.empty()) ImGui::TextWrapped("%s", d.caption.c_str());
    ImGui::End();
  }
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace efgsim::render
