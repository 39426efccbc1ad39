#include "render/overlay.hpp"

#include <algorithm>
#include <filesystem>
#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include "render/offscreen_gl.hpp"

namespace efgsim::render {
namespace {

const char* kFonts[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                        "/usr/share/fonts/TTF/DejaVuSans.ttf"};

ImVec4 toIm(Color c) {
  return {c.r, c.g, c.b, c.a};
}

ImGuiWindowFlags fixedWindow() {
  return ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
         ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar;
}

}  // namespace

Overlay::Overlay(int width, int height, float fps) : w_(width), h_(height), dt_(1.0f / fps) {
  IMGUI_CHECKVERSION();
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGuiContext* mine = ImGui::CreateContext();
  context_ = mine;
  ImGui::SetCurrentContext(mine);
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
  if (!ImGui_ImplOpenGL3_Init("#version 330")) {
    ImGui::DestroyContext(mine);
    ImGui::SetCurrentContext(previous);
    throw RenderError("the Dear ImGui OpenGL 3 backend did not initialise");
  }
}

Overlay::~Overlay() {
  ImGui::SetCurrentContext(static_cast<ImGuiContext*>(context_));
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(static_cast<ImGuiContext*>(context_));
}

void Overlay::draw(const OverlayData& d, bool panel, const std::function<void()>& more,
                   const std::function<void()>& input, float deltaTime) {
  ImGui::SetCurrentContext(static_cast<ImGuiContext*>(context_));
  ImGuiIO& io = ImGui::GetIO();
  io.DeltaTime = deltaTime > 0.0f ? deltaTime : dt_;
  if (input) input();
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  const float s = static_cast<float>(h_) / 720.0f;
  drawLegend(d, s);
  if (panel) drawPanel(d, s);
  if (more) more();
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

// The time label and the legend, top right.
void Overlay::drawLegend(const OverlayData& d, float s) {
  const ImGuiWindowFlags fixed = fixedWindow();
  // Time label and legend, top right.
  ImGui::SetNextWindowPos(ImVec2(static_cast<float>(w_) - 230.0f * s, 10.0f * s));
  // Its height from the font's own line height (a fixed height per row clipped the third
  // beam at small frame sizes, where the font does not shrink with the frame).
  const float legendRows = 1.0f + static_cast<float>(d.legend.size());
  const ImGuiStyle& style = ImGui::GetStyle();
  ImGui::SetNextWindowSize(ImVec2(
      220.0f * s, 2.0f * style.WindowPadding.y + legendRows * ImGui::GetFrameHeightWithSpacing()));
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("legend", nullptr, fixed);
  ImGui::Text("t = %.3f", d.t);
  for (const auto& [name, c] : d.legend) {
    const float side = ImGui::GetTextLineHeight();
    ImGui::ColorButton(("##" + name).c_str(), toIm(c),
                       ImGuiColorEditFlags_NoTooltip | ImGuiColorEditFlags_NoBorder,
                       ImVec2(side, side));
    ImGui::SameLine();
    ImGui::Text("beam %s", name.c_str());
  }
  ImGui::End();
}

// The state table, the energy history and the caption, top left.
void Overlay::drawPanel(const OverlayData& d, float s) {
  const ImGuiWindowFlags fixed = fixedWindow();
  {
    const float rows =
        4.0f + 3.0f * static_cast<float>(d.joints.size()) + static_cast<float>(d.drives.size());
    const float captionLines =
        d.caption.empty()
            ? 0.0f
            : 1.0f + static_cast<float>(std::count(d.caption.begin(), d.caption.end(), '\n'));
    ImGui::SetNextWindowPos(ImVec2(10.0f * s, 10.0f * s));
    ImGui::SetNextWindowSize(
        ImVec2(440.0f * s, (120.0f + 22.0f * rows + 20.0f * captionLines) * s));
    ImGui::SetNextWindowBgAlpha(0.8f);
    ImGui::Begin("state", nullptr, fixed);
    // The state table: two quantities per row, each a name and a value.
    if (ImGui::BeginTable("table", 4, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp)) {
      ImGui::TableSetupColumn("n1", ImGuiTableColumnFlags_WidthStretch, 0.7f);
      ImGui::TableSetupColumn("v1", ImGuiTableColumnFlags_WidthStretch, 1.0f);
      ImGui::TableSetupColumn("n2", ImGuiTableColumnFlags_WidthStretch, 0.8f);
      ImGui::TableSetupColumn("v2", ImGuiTableColumnFlags_WidthStretch, 1.0f);
      int column = 0;
      auto cell = [&column](const char* name, const char* fmt, auto value) {
        if (column % 4 == 0) ImGui::TableNextRow();
        ImGui::TableSetColumnIndex(column % 4);
        ImGui::TextUnformatted(name);
        ImGui::TableSetColumnIndex(column % 4 + 1);
        ImGui::Text(fmt, value);
        column += 2;
      };
      cell("t", "%.5f", d.t);
      cell("step", "%ld", d.step);
      cell("E_kin", "%.6g", d.kinetic);
      cell("E_strain", "%.6g", d.strain);
      cell("E_stop", "%.6g", d.stop);
      cell("W_ext", "%.6g", d.work);
      cell("E_total", "%.6g", d.total);
      cell("drift", "%.2e", d.drift);
      if (d.hasGravity) cell("E_gravity", "%.6g", d.gravity);
      for (const auto& j : d.joints) {
        column = 0;
        ImGui::TableNextRow();
        ImGui::TableSetColumnIndex(0);
        ImGui::Text("joint %s", j.name.c_str());
        ImGui::TableSetColumnIndex(1);
        ImGui::TextUnformatted(j.contact.c_str());
        column = 4;
        cell("xi", "%.6f", j.xi);
        cell("xi_dot", "%.5g", j.xiDot);
        cell("residual", "%.2e", j.residual);
        cell("stop force", "%.5g", j.stopForce);
      }
      for (const auto& m : d.drives) {  // a drive's name and rate g'(t), e.g. phi' [rad/time]
        column = 0;
        cell("drive", "%s", m.name.c_str());
        cell((m.component + "'").c_str(), "%.5g", m.rate);
      }
      ImGui::EndTable();
    }
    if (!d.energyHistory.empty())
      ImGui::PlotLines(
          "##energy", d.energyHistory.data(), static_cast<int>(d.energyHistory.size()), 0,
          d.hasGravity ? "E_kin + E_strain + E_stop + E_gravity" : "E_kin + E_strain + E_stop",
          FLT_MAX, FLT_MAX, ImVec2(420.0f * s, 80.0f * s));
    if (!d.caption.empty()) ImGui::TextWrapped("%s", d.caption.c_str());
    ImGui::End();
  }
}

}  // namespace efgsim::render
