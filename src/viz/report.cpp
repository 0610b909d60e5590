/// @file
/// @brief The self-contained HTML report.
#include "nav4d/viz/report.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"

namespace nav4d::viz {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError("cannot read picture '" + file.string() + "' for the report");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string data_uri(const fs::path& file) {
  const std::string ext = file.extension().string();
  const std::string mime = ext == ".svg" ? "image/svg+xml" : ext == ".png" ? "image/png" : "application/octet-stream";
  return "data:" + mime + ";base64," + base64(read_bytes(file));
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

const char* kStyle = R"(
body{font-family:DejaVu Sans,Arial,sans-serif;margin:0;background:#f4f5f7;color:#222}
header{position:sticky;top:0;background:#fff;border-bottom:1px solid #ccc;padding:8px 16px;z-index:10}
header h1{font-size:18px;margin:0 0 6px 0}
#timeline{width:60%;vertical-align:middle}
#tlabel{font-family:monospace;margin-left:10px}
main{padding:12px 16px}
section{background:#fff;border:1px solid #ddd;border-radius:6px;margin:12px 0;padding:10px}
section h2{font-size:15px;margin:2px 0 8px 0}
.pic{position:relative;display:inline-block;max-width:100%}
.pic img{display:block;max-width:100%;height:auto}
.marker{position:absolute;width:14px;height:14px;margin:-7px 0 0 -7px;border:3px solid #e0218a;border-radius:50%;pointer-events:none;box-sizing:border-box}
table{border-collapse:collapse}td{padding:2px 10px;border-bottom:1px solid #eee}td:first-child{color:#555}
canvas{border:1px solid #ccc;background:#fff;cursor:grab}
.grid{display:flex;flex-wrap:wrap;gap:10px}
)";

const char* kScript = R"JS(
(function(){
  var errors = 0;
  window.addEventListener('error', function(){ errors++; document.body.dataset.errors = errors; });
  document.body.dataset.errors = 0;
  var R = JSON.parse(document.getElementById('nav4d-data').textContent);
  var slider = document.getElementById('timeline');
  var label = document.getElementById('tlabel');
  slider.max = Math.max(0, R.t.length - 1);
  // 3-D view: drag to rotate, wheel to zoom.
  var cv = document.getElementById('view3d'), ctx = cv.getContext('2d');
  var yaw = -0.8, pitch = 0.5, zoom = 1.0, idx = 0, drag = null;
  var lo = [1e300,1e300,1e300], hi = [-1e300,-1e300,-1e300];
  R.p.forEach(function(p){ for (var k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); } });
  // The visual fixed points widen the view to the middle 90 % of them on each axis (the far few
  // would shrink the trajectory to a dot).
  if (R.l.length) {
    for (var k = 0; k < 3; k++) {
      var c = R.l.map(function(p){ return p[k]; }).sort(function(a, b){ return a - b; });
      lo[k] = Math.min(lo[k], c[Math.floor(0.05 * (c.length - 1))]);
      hi[k] = Math.max(hi[k], c[Math.ceil(0.95 * (c.length - 1))]);
    }
  }
  var ctr = [0,1,2].map(function(k){ return 0.5 * (lo[k] + hi[k]); });
  var span = Math.max(1e-6, hi[0]-lo[0], hi[1]-lo[1], hi[2]-lo[2]);
  function project(p){
    var x = p[0]-ctr[0], y = p[1]-ctr[1], z = p[2]-ctr[2];
    var cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    var u = cy*x - sy*y, w = sy*x + cy*y;
    var v = cp*z - sp*w;
    var s = zoom * 0.8 * Math.min(cv.width, cv.height) / span;
    return [cv.width/2 + s*u, cv.height/2 - s*v];
  }
  function draw3d(){
    ctx.clearRect(0, 0, cv.width, cv.height);
    var axes = [[[1,0,0],'x','#c00'],[[0,1,0],'y','#080'],[[0,0,1],'z','#00c']];
    var o = project(lo);
    axes.forEach(function(a){
      var e = [lo[0]+a[0][0]*span*0.3, lo[1]+a[0][1]*span*0.3, lo[2]+a[0][2]*span*0.3], q = project(e);
      ctx.strokeStyle = a[2]; ctx.beginPath(); ctx.moveTo(o[0], o[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
      ctx.fillStyle = a[2]; ctx.fillText(a[1] + ' [m]', q[0]+4, q[1]);
    });
    ctx.fillStyle = 'rgba(40,90,200,0.55)';
    R.l.forEach(function(p){ var q = project(p); ctx.fillRect(q[0] - 1, q[1] - 1, 2, 2); });
    ctx.strokeStyle = '#d22'; ctx.lineWidth = 1.5; ctx.beginPath();
    R.p.forEach(function(p, i){ var q = project(p); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
    ctx.stroke(); ctx.lineWidth = 1;
    if (R.p.length) { var m = project(R.p[idx]); ctx.strokeStyle = '#e0218a'; ctx.lineWidth = 3; ctx.beginPath(); ctx.arc(m[0], m[1], 7, 0, 2*Math.PI); ctx.stroke(); ctx.lineWidth = 1; }
    ctx.fillStyle = '#555'; ctx.fillText('drag: rotate, wheel: zoom (span ' + span.toPrecision(3) + ' m)', 8, cv.height - 8);
  }
  cv.addEventListener('mousedown', function(e){ drag = [e.clientX, e.clientY]; });
  window.addEventListener('mouseup', function(){ drag = null; });
  window.addEventListener('mousemove', function(e){
    if (!drag) return;
    yaw += (e.clientX - drag[0]) * 0.01; pitch += (e.clientY - drag[1]) * 0.01;
    pitch = Math.max(-1.55, Math.min(1.55, pitch)); drag = [e.clientX, e.clientY]; draw3d();
  });
  cv.addEventListener('wheel', function(e){ e.preventDefault(); zoom *= e.deltaY < 0 ? 1.1 : 1/1.1; draw3d(); }, {passive:false});
  function setIndex(i){
    idx = Math.max(0, Math.min(R.t.length - 1, i));
    R.views.forEach(function(v){
      var el = document.getElementById(v.id + '-marker');
      if (!el || !v.m.length) return;
      var q = v.m[Math.min(idx, v.m.length - 1)];
      el.style.left = (100 * q[0] / v.w).toFixed(3) + '%';
      el.style.top = (100 * q[1] / v.h).toFixed(3) + '%';
    });
    label.textContent = 't = ' + (R.t.length ? R.t[idx].toFixed(2) : '0') + ' s';
    if (R.timed.length && R.t.length) {
      var tc = R.t[idx], best = 0;
      for (var j = 0; j < R.timed.length; j++) { if (R.timed[j].t <= tc) best = j; }
      R.timed[best].img.forEach(function(src, n){ var im = document.getElementById('timed-' + n); if (im && src) im.src = src; });
      document.getElementById('timed-label').textContent = '(frame at t = ' + R.timed[best].t.toFixed(2) + ' s)';
      document.body.dataset.timed = best;
    }
    document.body.dataset.index = idx;
    draw3d();
  }
  slider.addEventListener('input', function(){ setIndex(parseInt(slider.value, 10)); });
  var h = location.hash.match(/t=([0-9.]+)/);
  if (h) { slider.value = Math.round(parseFloat(h[1]) * (R.t.length - 1)); slider.dispatchEvent(new Event('input')); }
  else setIndex(0);
  document.body.dataset.ready = 1;
})();
)JS";

}  // namespace

void write_report(const fs::path& file, const ReportInput& in) {
  // Written as it is made: the pictures' data URIs (tens of MB with perception frames) go straight
  // to the file, none of them copied into a page-sized string or escaped as a JSON string (base64
  // needs no escaping).
  write_file_atomically(file, [&](std::ostream& os) {
    os << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape(in.title)
       << "</title><style>" << kStyle << "</style></head><body>\n<header><h1>" << escape(in.title)
       << "</h1><label>timeline <input type=\"range\" id=\"timeline\" min=\"0\" max=\"0\" value=\"0\" "
          "step=\"1\"></label><span id=\"tlabel\"></span></header>\n<main>\n";
    json data = {{"t", in.times}, {"p", json::array()}, {"views", json::array()}, {"l", json::array()}};
    for (const auto& p : in.positions) data["p"].push_back({p.x(), p.y(), p.z()});
    for (const auto& p : in.landmarks) data["l"].push_back({p.x(), p.y(), p.z()});
    os << "<section><h2>Summary</h2><table>";
    for (const auto& [k, v] : in.figures) os << "<tr><td>" << escape(k) << "</td><td>" << escape(v) << "</td></tr>";
    os << "</table></section>\n";
    os << "<section><h2>3-D trajectory" << (in.landmarks.empty() ? "" : " and visual fixed points")
       << "</h2><canvas id=\"view3d\" width=\"820\" height=\"520\"></canvas></section>\n";
    int k = 0;
    for (const auto& pic : in.pictures) {
      std::string id = std::to_string(k++);
      id.insert(0, 1, 'v');
      json m = json::array();
      for (const auto& q : pic.marker_px) m.push_back({q.x(), q.y()});
      data["views"].push_back({{"id", id}, {"w", pic.width}, {"h", pic.height}, {"m", m}});
      os << "<section><h2>" << escape(pic.title) << "</h2><div class=\"pic\"><img alt=\"" << escape(pic.title)
         << "\" src=\"" << data_uri(pic.file) << "\" width=\"" << pic.width << "\" height=\"" << pic.height << "\">";
      if (!pic.marker_px.empty()) os << "<div class=\"marker\" id=\"" << id << "-marker\"></div>";
      os << "</div></section>\n";
    }
    if (!in.timed.empty()) {
      os << "<section><h2>Perception at the timeline's time <span id=\"timed-label\"></span></h2><div class=\"grid\">";
      for (std::size_t i = 0; i < in.timed_titles.size(); ++i) {
        os << "<figure><img id=\"timed-" << i << "\" alt=\"" << escape(in.timed_titles[i]) << "\"><figcaption>"
           << escape(in.timed_titles[i]) << "</figcaption></figure>";
      }
      os << "</div></section>\n";
    }
    for (const auto& section : in.image_sections) {
      if (section.images.empty()) continue;
      os << "<section><h2>" << escape(section.heading) << "</h2><div class=\"grid\">";
      for (const auto& [title, f] : section.images) {
        os << "<figure><img alt=\"" << escape(title) << "\" src=\"" << data_uri(f) << "\"><figcaption>" << escape(title)
           << "</figcaption></figure>";
      }
      os << "</div></section>\n";
    }
    // The data: the small parts through JSON, then the timed pictures' URIs one by one.
    std::string head = data.dump();
    head.pop_back();  // the closing brace
    os << "</main>\n<script type=\"application/json\" id=\"nav4d-data\">" << head << ",\"timed\":[";
    for (std::size_t i = 0; i < in.timed.size(); ++i) {
      const auto& [t, files] = in.timed[i];
      os << (i ? "," : "") << "{\"t\":" << json(t).dump() << ",\"img\":[";
      for (std::size_t n = 0; n < files.size(); ++n) {
        os << (n ? ",\"" : "\"") << (fs::exists(files[n]) ? data_uri(files[n]) : std::string()) << '"';
      }
      os << "]}";
    }
    os << "]}</script>\n<script>" << kScript << "</script>\n</body></html>\n";
  });
}

}  // namespace nav4d::viz
