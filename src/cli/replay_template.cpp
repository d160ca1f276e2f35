// The replay page template (see replay_template.hpp). Three raw-string pieces
// (each under the 64 KiB ISO limit for one literal): head and style, body, script.
#include "replay_template.hpp"

namespace salsa::cli {

namespace {

constexpr const char* kHead = R"SALSA(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="salsa replay">
<title>@@SALSA_TITLE@@</title>
<style>
  body { font: 13px/1.35 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; margin: 0; color: #222; background: #fafafa; }
  header { padding: 8px 14px 4px; }
  h1 { font-size: 17px; margin: 0 0 4px; }
  #subtitle { color: #555; }
  #controls { position: sticky; top: 0; z-index: 2; background: #fff; border-bottom: 1px solid #ddd; padding: 6px 14px; display: flex; gap: 8px; align-items: center; flex-wrap: wrap; }
  #controls button { font: inherit; padding: 2px 9px; min-width: 34px; }
  #scrub { flex: 1 1 300px; min-width: 200px; }
  #clock { font-variant-numeric: tabular-nums; min-width: 210px; }
  #legend { display: flex; gap: 14px; flex-wrap: wrap; align-items: center; padding: 4px 14px; color: #333; }
  .sw { display: inline-block; width: 18px; height: 10px; vertical-align: middle; margin-right: 4px; border-radius: 2px; }
  #picker { padding: 4px 14px; }
  #picker summary { cursor: pointer; font-weight: 600; }
  #picker table { border-collapse: collapse; margin-top: 4px; }
  #picker th, #picker td { padding: 2px 8px; border-bottom: 1px solid #e4e4e4; text-align: left; font-variant-numeric: tabular-nums; }
  #picker tr.on td { background: #eef5ff; }
  #picker tr { cursor: pointer; }
  .end-finished { color: #1a7f37; } .end-collision { color: #c62828; font-weight: 600; }
  .end-out_of_bounds { color: #c62828; font-weight: 600; } .end-timeout { color: #b26a00; font-weight: 600; }
  #panels { display: flex; flex-wrap: wrap; gap: 10px; padding: 6px 14px 20px; }
  .panel { background: #fff; border: 1px solid #ddd; border-radius: 4px; padding: 6px 8px; }
  .panel h2 { font-size: 13px; margin: 0 0 3px; font-weight: 600; }
  .panel .meta { color: #555; margin-bottom: 3px; }
  .panel canvas { display: block; }
  .readout { font: 10.5px/1.35 ui-monospace, "DejaVu Sans Mono", monospace; white-space: pre-wrap; color: #333; margin-top: 3px; }
  #selftest { display: none; }
</style>
</head>
)SALSA";

constexpr const char* kBody = R"SALSA(<body>
<header>
  <h1 id="title">@@SALSA_TITLE@@</h1>
  <div id="subtitle"></div>
</header>
<div id="controls">
  <button id="play" title="play / pause (space)">&#9654;</button>
  <button id="back" title="one step back (left arrow)">&#9664;|</button>
  <button id="fwd" title="one step forward (right arrow)">|&#9654;</button>
  <input id="scrub" type="range" min="0" max="0" step="1" value="0" aria-label="frame">
  <span id="clock">t = 0.00 s</span>
  <label>speed <select id="speed">
    <option value="0.25">0.25x</option><option value="0.5">0.5x</option><option value="1" selected>1x</option>
    <option value="2">2x</option><option value="4">4x</option><option value="8">8x</option>
  </select></label>
  <label>size <select id="size">
    <option value="32">small</option><option value="45">medium</option><option value="60">large</option>
  </select></label>
  <label><input id="show-plan" type="checkbox" checked> plan</label>
  <label>belief of <select id="belief-of">
    <option value="0" selected>agent 0</option><option value="1">agent 1</option><option value="both">both</option>
    <option value="none">none</option>
  </select></label>
</div>
<div id="legend"></div>
<details id="picker" open>
  <summary>Episodes (click a row to show or hide it; from episodes.csv)</summary>
  <table id="episode-table"><thead><tr>
    <th>show</th><th>run</th><th>scenario</th><th>episode</th><th>end state</th><th>switches 0 / 1</th>
    <th>max norm. risk 0 / 1</th><th>replans 0 / 1</th><th>solver failures 0 / 1</th><th>min distance [m]</th><th>steps</th>
  </tr></thead><tbody></tbody></table>
</details>
<main id="panels"></main>
<pre id="selftest"></pre>
<script id="salsa-data" type="application/json">@@SALSA_DATA@@</script>
)SALSA";

constexpr const char* kScript = R"SALSA(<script>
"use strict";
// salsa replay: draws the episodes of the embedded data (no network, no library).
// The world is drawn to scale: y (along the sidewalk) to the right, x (lateral) up,
// as in the paper's trace figure. #frame=K opens at step K, #size=S at S px/m; #selftest runs the
// page's own checks and writes a JSON report into <pre id="selftest">.
window.__salsaErrors = [];
window.addEventListener("error", function (e) { window.__salsaErrors.push(String(e.message || e)); });
(function () {
  const DATA = JSON.parse(document.getElementById("salsa-data").textContent);
  const W = DATA.world;
  const MARGIN_X = 28;       // [px] left and right of the sidewalk's ends
  const PAD_M = 0.55;        // [m] drawn beyond each sidewalk edge
  const TOP = 16;            // [px] above the drawn band
  const XMAX = W.width / 2 + PAD_M;  // [m] lateral position at the top of the drawing
  let SCALE = 60;            // [px/m] world canvas scale (the size menu sets it)
  let WORLD_W = 0, WORLD_H = 0;      // [px] world canvas size at SCALE
  function setScale(s) {
    SCALE = s;
    WORLD_W = Math.round(W.length * SCALE + 2 * MARGIN_X);
    WORLD_H = Math.round((W.width + 2 * PAD_M) * SCALE + TOP + 22);
  }
  setScale(DATA.episodes.length <= 2 ? 60 : 32);
  const CHART_H = 96, INPUT_H = 78;
  const BG = "#ffffff", WALK = "#ececec", GREY = "#b8b8b8";
  const COMP = [{name: "passes on my left", col: [23, 162, 184]},
                {name: "passes on my right", col: [194, 24, 91]},
                {name: "keeps its heading", col: [128, 128, 0]}];
  const PLAN_DOT = 2.6;      // [px] radius of a plan point

  // ---- data decoding -------------------------------------------------------
  function bytes(b64) {
    const s = atob(b64), out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
    return out.buffer;
  }
  const f32 = (b) => new Float32Array(bytes(b));
  const i16 = (b) => new Int16Array(bytes(b));
  const u8 = (b) => new Uint8Array(bytes(b));

  function agentColour(ep, a) {
    if (a === 0) return ep.agents[0].kind === "cei" ? "#8e44ad" : "#666";
    const k = ep.agents[1].kind;
    if (k === "cei") return "#e67e22";
    if (k === "social-forces") return "#d62728";
    if (/risk-averse/.test(ep.run)) return "#2ca02c";
    return "#1f77b4";
  }

  const N = W.belief_points, BF = 10;
  const EPISODES = DATA.episodes.map(function (ep, index) {
    const e = Object.assign({}, ep);
    e.index = index;
    e.agents = ep.agents.map(function (ag) {
      const a = Object.assign({}, ag);
      a.state = ag.n > 0 ? f32(ag.state) : new Float32Array(0);
      if (ag.cei) {
        a.risk = f32(ag.cei.risk);
        a.argmax = i16(ag.cei.argmax);
        a.flags = u8(ag.cei.flags);
        a.plan = i16(ag.cei.plan);
        a.belief = i16(ag.cei.belief);
      }
      return a;
    });
    e.colours = [agentColour(e, 0), agentColour(e, 1)];
    e.passStep = passStep(e);
    return e;
  });

  // The agent's state at step k (its last one once it has finished): x, y, heading, v_lon, v_lat, u0, u1, u2.
  function state(ag, k) {
    if (ag.n === 0) return null;
    const i = Math.min(k, ag.n - 1) * 9, s = ag.state;
    return {x: s[i], y: s[i + 1], h: s[i + 2], vlon: s[i + 3], vlat: s[i + 4], u: [s[i + 5], s[i + 6], s[i + 7]],
            moving: k < ag.n};
  }
  // First step at which agent 0 is beyond agent 1 (y0 > y1, MODEL 4); null: never.
  function passStep(e) {
    if (e.agents[0].n === 0 || e.agents[1].n === 0) return null;
    for (let k = 0; k < e.steps; ++k) {
      const a = state(e.agents[0], k), b = state(e.agents[1], k);
      if (a.y > b.y) return k;
    }
    return null;
  }
  // A CEI agent's internals at step k, or null when it did not decide at k.
  function cei(ag, k) {
    if (!ag.cei || k >= ag.n) return null;
    const r = ag.risk, i = k * 6, f = ag.flags[k];
    const plan = [], belief = [];
    for (let j = 0; j < N; ++j) plan.push([ag.plan[(k * N + j) * 2] / 1000, ag.plan[(k * N + j) * 2 + 1] / 1000]);
    for (let j = 0; j < N; ++j) {
      const o = (k * N + j) * BF, b = ag.belief;
      belief.push({mu: [b[o] / 1000, b[o + 1] / 1000, b[o + 2] / 1000],
                   sd: [b[o + 3] / 1000, b[o + 4] / 1000, b[o + 5] / 1000],
                   w: [b[o + 6] / 10000, b[o + 7] / 10000, b[o + 8] / 10000], y: b[o + 9] / 1000});
    }
    return {before: {risk: r[i], coll: r[i + 1], side: r[i + 2], k: ag.argmax[k * 2]},
            after: {risk: r[i + 3], coll: r[i + 4], side: r[i + 5], k: ag.argmax[k * 2 + 1]},
            solved: (f & 1) !== 0, replanned: (f & 2) !== 0, failed: (f & 4) !== 0, plan: plan, belief: belief};
  }

  // ---- world drawing ---------------------------------------------------------
  const X = (y) => MARGIN_X + y * SCALE;        // along the sidewalk -> canvas x
  const Y = (x) => TOP + (XMAX - x) * SCALE;    // lateral -> canvas y (x up)
  const rgba = (c, a) => "rgba(" + c[0] + "," + c[1] + "," + c[2] + "," + a + ")";

  function drawSidewalk(ctx) {
    ctx.fillStyle = BG;
    ctx.fillRect(0, 0, WORLD_W, WORLD_H);
    ctx.fillStyle = WALK;
    ctx.fillRect(X(0), Y(W.width / 2), W.length * SCALE, W.width * SCALE);
    ctx.strokeStyle = "#222";
    ctx.lineWidth = 2;
    for (const e of [W.width / 2, -W.width / 2]) {
      ctx.beginPath(); ctx.moveTo(X(0), Y(e)); ctx.lineTo(X(W.length), Y(e)); ctx.stroke();
    }
    ctx.strokeStyle = "#d2d2d2"; ctx.lineWidth = 1; ctx.setLineDash([4, 4]);
    ctx.beginPath(); ctx.moveTo(X(0), Y(0)); ctx.lineTo(X(W.length), Y(0)); ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = "#666"; ctx.font = "10px sans-serif"; ctx.textAlign = "center";
    for (let y = 0; y <= W.length + 1e-9; y += 1) {
      ctx.fillRect(X(y) - 0.5, Y(-W.width / 2 - PAD_M) - 4, 1, 4);
      if (y % 5 === 0) ctx.fillText(y + " m", X(y), Y(-W.width / 2 - PAD_M) + 10);
    }
    ctx.textAlign = "left";
    ctx.fillText("x = +" + (W.width / 2).toFixed(2) + " m", 2, Y(W.width / 2) - 3);
  }

  function drawTrail(ctx, e, a, k) {
    const ag = e.agents[a];
    if (ag.n === 0) return;
    const last = Math.min(k, ag.n - 1);
    const pass = e.passStep === null ? Infinity : e.passStep;
    ctx.lineWidth = 2.2;
    for (const part of [[0, Math.min(last, pass), e.colours[a]], [pass, last, GREY]]) {
      if (part[1] <= part[0]) continue;
      ctx.strokeStyle = part[2];
      ctx.beginPath();
      for (let i = part[0]; i <= part[1]; ++i) {
        const s = state(ag, i);
        if (i === part[0]) ctx.moveTo(X(s.y), Y(s.x)); else ctx.lineTo(X(s.y), Y(s.x));
      }
      ctx.stroke();
    }
  }

  // Bands mu +- sd of each mixture component at the belief points, opacity by weight.
  function drawBelief(ctx, c, log) {
    const pts = c.belief;
    for (let j = 0; j < 3; ++j) {
      let w = 0;
      for (const q of pts) w += q.w[j] / pts.length;
      ctx.fillStyle = rgba(COMP[j].col, 0.06 + 0.45 * Math.min(1, Math.max(0, w)));
      ctx.beginPath();
      for (let i = 0; i < pts.length; ++i) ctx.lineTo(X(pts[i].y), Y(pts[i].mu[j] + Math.abs(pts[i].sd[j])));
      for (let i = pts.length - 1; i >= 0; --i) ctx.lineTo(X(pts[i].y), Y(pts[i].mu[j] - Math.abs(pts[i].sd[j])));
      ctx.closePath();
      ctx.fill();
      ctx.strokeStyle = rgba(COMP[j].col, 0.9);
      ctx.fillStyle = rgba(COMP[j].col, 0.9);
      ctx.lineWidth = 1;
      ctx.beginPath();
      for (let i = 0; i < pts.length; ++i) ctx.lineTo(X(pts[i].y), Y(pts[i].mu[j]));
      ctx.stroke();
      for (let i = 0; i < pts.length; ++i) {
        const px = X(pts[i].y), py = Y(pts[i].mu[j]);
        ctx.fillRect(px - 1.5, py - 1.5, 3, 3);
        if (log) log[i].push([px, py]);
      }
    }
  }

  // The plan through its positions at the belief times, from the agent's position.
  function drawPlan(ctx, s, c, colour, log) {
    ctx.strokeStyle = colour; ctx.lineWidth = 1.5; ctx.setLineDash([5, 3]);
    ctx.beginPath(); ctx.moveTo(X(s.y), Y(s.x));
    for (const p of c.plan) ctx.lineTo(X(p[1]), Y(p[0]));
    ctx.stroke(); ctx.setLineDash([]);
    ctx.fillStyle = colour;
    for (const p of c.plan) {
      const px = X(p[1]), py = Y(p[0]);
      ctx.beginPath(); ctx.arc(px, py, PLAN_DOT, 0, 2 * Math.PI); ctx.fill();
      if (log) log.push([px, py]);
    }
    const k = c.before.k;  // the arg max of risk_before: a ring around its plan point
    if (k >= 0 && k < c.plan.length) {
      ctx.strokeStyle = "#000"; ctx.lineWidth = 1.2;
      ctx.beginPath(); ctx.arc(X(c.plan[k][1]), Y(c.plan[k][0]), 6, 0, 2 * Math.PI); ctx.stroke();
    }
  }

  // The body: its collision disc (radius = half the collision distance), heading, the bicycle's wheelbase.
  function drawAgent(ctx, s, kind, colour) {
    const r = W.collision_distance / 2 * SCALE, px = X(s.y), py = Y(s.x);
    const dx = Math.sin(s.h), dy = -Math.cos(s.h);  // heading on the canvas: y right, x up
    if (kind === "bicycle") {
      const half = W.wheelbase / 2 * SCALE;
      ctx.strokeStyle = colour; ctx.lineWidth = 5; ctx.lineCap = "round";
      ctx.beginPath(); ctx.moveTo(px - dx * half, py - dy * half); ctx.lineTo(px + dx * half, py + dy * half);
      ctx.stroke(); ctx.lineCap = "butt";
    }
    ctx.fillStyle = colour; ctx.globalAlpha = s.moving ? 0.85 : 0.45;
    ctx.beginPath(); ctx.arc(px, py, r, 0, 2 * Math.PI); ctx.fill();
    ctx.globalAlpha = 1;
    ctx.strokeStyle = "#111"; ctx.lineWidth = 1.2;
    ctx.beginPath(); ctx.arc(px, py, r, 0, 2 * Math.PI); ctx.stroke();
    ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(px, py); ctx.lineTo(px + dx * r * 2.2, py + dy * r * 2.2); ctx.stroke();
  }

  function drawWorld(p, k) {
    const e = p.ep, ctx = p.world;
    const log = {step: k, plan: [], belief: [], agent: null};
    for (let j = 0; j < N; ++j) log.belief.push([]);
    drawSidewalk(ctx);
    for (let a = 0; a < 2; ++a) drawTrail(ctx, e, a, k);
    for (let a = 0; a < 2; ++a) {
      const c = cei(e.agents[a], k);
      const of = beliefOf.value;
      if (c && (of === "both" || of === String(a))) drawBelief(ctx, c, a === 0 ? log.belief : null);
    }
    for (let a = 0; a < 2; ++a) {
      const c = cei(e.agents[a], k);
      if (c && showPlan.checked) drawPlan(ctx, state(e.agents[a], k), c, e.colours[a], a === 0 ? log.plan : null);
    }
    for (let a = 0; a < 2; ++a) {
      const s = state(e.agents[a], k);
      if (!s) continue;
      drawAgent(ctx, s, e.agents[a].kind, e.colours[a]);
      if (a === 0) log.agent = [X(s.y), Y(s.x)];
    }
    p.log = log;
  }

  // ---- charts ------------------------------------------------------------------
  function chartFrame(ctx, w, h, lo, hi, label) {
    ctx.fillStyle = BG; ctx.fillRect(0, 0, w, h);
    ctx.strokeStyle = "#ccc"; ctx.lineWidth = 1;
    ctx.strokeRect(MARGIN_X + 0.5, 4.5, w - 2 * MARGIN_X, h - 18);
    ctx.fillStyle = "#555"; ctx.font = "10px sans-serif"; ctx.textAlign = "right";
    ctx.fillText(String(hi), MARGIN_X - 3, 12); ctx.fillText(String(lo), MARGIN_X - 3, h - 14);
    ctx.textAlign = "left"; ctx.fillText(label, MARGIN_X + 4, 14);
  }
  const TX = (k) => MARGIN_X + (k / Math.max(1, maxSteps - 1)) * (WORLD_W - 2 * MARGIN_X);

  function drawRisk(p, k) {
    const e = p.ep, ctx = p.risk, h = CHART_H;
    let hi = 1;
    for (const ag of e.agents) if (ag.cei) {
      hi = Math.max(hi, ag.threshold * 1.25);
      for (let i = 0; i < ag.n; ++i) hi = Math.max(hi, ag.risk[i * 6], ag.risk[i * 6 + 3]);
    }
    hi = Math.ceil(hi * 10) / 10;
    const RY = (r) => 4 + (1 - r / hi) * (h - 18);
    chartFrame(ctx, WORLD_W, h, 0, hi, "risk before (solid), after (thin); threshold dashed; \u25B2 replan, \u2716 solver failure");
    for (let a = 0; a < 2; ++a) {
      const ag = e.agents[a];
      if (!ag.cei) continue;
      ctx.strokeStyle = e.colours[a]; ctx.setLineDash([6, 4]); ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(TX(0), RY(ag.threshold)); ctx.lineTo(TX(maxSteps - 1), RY(ag.threshold)); ctx.stroke();
      ctx.setLineDash([]);
      for (const col of [[3, 0.8], [0, 1.8]]) {
        ctx.lineWidth = col[1]; ctx.beginPath();
        for (let i = 0; i < ag.n; ++i) ctx.lineTo(TX(i), RY(ag.risk[i * 6 + col[0]]));
        ctx.stroke();
      }
      ctx.fillStyle = e.colours[a];
      for (let i = 0; i < ag.n; ++i) {
        const f = ag.flags[i];
        if (f & 2) { ctx.beginPath(); ctx.moveTo(TX(i), h - 15); ctx.lineTo(TX(i) - 3, h - 9); ctx.lineTo(TX(i) + 3, h - 9); ctx.fill(); }
        if (f & 4) {
          ctx.strokeStyle = "#c00"; ctx.lineWidth = 2; const x = TX(i), y = 12;
          ctx.beginPath(); ctx.moveTo(x - 4, y - 4); ctx.lineTo(x + 4, y + 4); ctx.moveTo(x + 4, y - 4); ctx.lineTo(x - 4, y + 4); ctx.stroke();
          ctx.strokeStyle = e.colours[a];
        }
      }
    }
    cursor(ctx, e, k, h);
  }

  function drawInputs(p, k) {
    const e = p.ep, ctx = p.inputs, h = INPUT_H, ag = e.agents[1];
    const kind = ag.kind;
    const names = kind === "bicycle" ? ["u_a", "u_delta"] : kind === "cei" ? ["u_lon", "u_lat", "u_omega"] : [];
    chartFrame(ctx, WORLD_W, h, -1, 1, names.length ? "agent 1's inputs: " + names.map((n, i) => n + " " + ["solid", "dashed", "dotted"][i]).join(", ")
               : "agent 1 (" + kind + ") takes no actions");
    const IY = (u) => 4 + (1 - (u + 1) / 2) * (h - 18);
    ctx.strokeStyle = "#ddd"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(TX(0), IY(0)); ctx.lineTo(TX(maxSteps - 1), IY(0)); ctx.stroke();
    const dashes = [[], [5, 3], [2, 2]];
    for (let c = 0; c < names.length; ++c) {
      ctx.strokeStyle = e.colours[1]; ctx.lineWidth = 1.4; ctx.setLineDash(dashes[c]);
      ctx.beginPath();
      for (let i = 0; i < ag.n; ++i) ctx.lineTo(TX(i), IY(Math.max(-1, Math.min(1, ag.state[i * 9 + 5 + c]))));
      ctx.stroke();
    }
    ctx.setLineDash([]);
    cursor(ctx, e, k, h);
  }

  function cursor(ctx, e, k, h) {
    if (e.passStep !== null) {
      ctx.strokeStyle = "#999"; ctx.setLineDash([2, 3]); ctx.lineWidth = 1;
      ctx.beginPath(); ctx.moveTo(TX(e.passStep), 4); ctx.lineTo(TX(e.passStep), h - 14); ctx.stroke(); ctx.setLineDash([]);
    }
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(TX(k) + 0.5, 4); ctx.lineTo(TX(k) + 0.5, h - 14); ctx.stroke();
  }

  function fmt(v, d) { return v === null || v === undefined || Number.isNaN(v) ? "-" : Number(v).toFixed(d); }

  function readout(p, k) {
    const e = p.ep, lines = [];
    for (let a = 0; a < 2; ++a) {
      const ag = e.agents[a], s = state(ag, k);
      if (!s) { lines.push("agent " + a + " (" + ag.kind + "): absent"); continue; }
      let line = "agent " + a + " (" + ag.kind + ")" + (s.moving ? "" : " finished") + ": x " + fmt(s.x, 2) + " y " +
                 fmt(s.y, 2) + " heading " + fmt(s.h, 2) + " v " + fmt(s.vlon, 2) + "/" + fmt(s.vlat, 2) + " u " +
                 s.u.map((u) => fmt(u, 2)).join(" ");
      const c = cei(ag, k);
      if (c) {
        line += "\n   risk before " + fmt(c.before.risk, 3) + " (collision " + fmt(c.before.coll, 3) + " + side " +
                fmt(c.before.side, 3) + " at k=" + c.before.k + ")  after " + fmt(c.after.risk, 3) + "  theta " +
                fmt(ag.threshold, 3) + (c.solved ? (c.replanned ? "  REPLANNED" : "  first plan") : "") +
                (c.failed ? "  SOLVER FAILED: braking plan" : "") + "\n   belief weights left/right/heading " +
                c.belief[0].w.map((w) => fmt(w, 3)).join(" / ");
      }
      lines.push(line);
    }
    p.readout.textContent = lines.join("\n");
  }

  // ---- panels, picker, controls ---------------------------------------------
  const panelsEl = document.getElementById("panels");
  const scrub = document.getElementById("scrub"), clock = document.getElementById("clock");
  const playBtn = document.getElementById("play"), speedSel = document.getElementById("speed");
  const showPlan = document.getElementById("show-plan"), beliefOf = document.getElementById("belief-of");
  let frame = 0, maxSteps = 1, playing = false, lastTime = null, carry = 0;

  function makeCanvas(w, h) {
    const c = document.createElement("canvas");
    c.width = w; c.height = h;
    return c;
  }
  const PANELS = EPISODES.map(function (e) {
    const div = document.createElement("div");
    div.className = "panel";
    div.dataset.episode = String(e.index);
    div.style.width = WORLD_W + "px";
    const h2 = document.createElement("h2");
    h2.textContent = e.run + ": " + e.scenario + ", episode " + e.episode + " (robot " + e.robot + ")";
    const meta = document.createElement("div");
    meta.className = "meta";
    meta.innerHTML = "";
    meta.append("end state ");
    const st = document.createElement("span");
    st.className = "end-" + e.end_state; st.textContent = e.end_state + (e.failed_agent >= 0 ? " (agent " + e.failed_agent + ")" : "");
    meta.append(st, "; switches " + fmt(e.switches[0], 0) + " / " + fmt(e.switches[1], 0) + "; max norm. risk " +
                fmt(e.max_norm_risk[0], 3) + " / " + fmt(e.max_norm_risk[1], 3) + "; " + e.steps + " steps, seed " + e.seed);
    const world = makeCanvas(WORLD_W, WORLD_H), risk = makeCanvas(WORLD_W, CHART_H), inputs = makeCanvas(WORLD_W, INPUT_H);
    world.className = "world";
    const ro = document.createElement("div");
    ro.className = "readout";
    div.append(h2, meta, world, risk, inputs, ro);
    panelsEl.append(div);
    if (e.agents[1].kind === "social-forces") inputs.style.display = "none";  // it takes no actions
    return {ep: e, div: div, world: world.getContext("2d"), risk: risk.getContext("2d"), inputs: inputs.getContext("2d"),
            readout: ro, canvases: [world, risk, inputs], shown: true, log: null};
  });
  function resizePanels() {
    for (const p of PANELS) {
      p.div.style.width = WORLD_W + "px";
      p.canvases[0].width = WORLD_W; p.canvases[0].height = WORLD_H;
      p.canvases[1].width = WORLD_W; p.canvases[2].width = WORLD_W;
    }
  }

  const tbody = document.querySelector("#episode-table tbody");
  PANELS.forEach(function (p) {
    const e = p.ep, tr = document.createElement("tr");
    tr.className = "on";
    const box = document.createElement("input");
    box.type = "checkbox"; box.checked = true;
    const salsa = e.switches[0] >= 2 && e.switches[1] >= 2 ? " (sidewalk salsa)" : "";
    const cells = [e.run, e.scenario, e.episode, null, fmt(e.switches[0], 0) + " / " + fmt(e.switches[1], 0) + salsa,
                   fmt(e.max_norm_risk[0], 3) + " / " + fmt(e.max_norm_risk[1], 3),
                   fmt(e.replans[0], 0) + " / " + fmt(e.replans[1], 0),
                   fmt(e.solver_failures[0], 0) + " / " + fmt(e.solver_failures[1], 0), fmt(e.min_distance, 3), e.steps];
    const first = document.createElement("td");
    first.append(box);
    tr.append(first);
    for (const c of cells) {
      const td = document.createElement("td");
      if (c === null) { td.className = "end-" + e.end_state; td.textContent = e.end_state; } else td.textContent = String(c);
      tr.append(td);
    }
    function toggle(on) { p.shown = on; box.checked = on; tr.className = on ? "on" : ""; p.div.style.display = on ? "" : "none"; relayout(); }
    tr.addEventListener("click", function (ev) { if (ev.target !== box) toggle(!p.shown); });
    box.addEventListener("change", function () { toggle(box.checked); });
    p.toggle = toggle;
    tbody.append(tr);
  });

  function relayout() {
    maxSteps = 1;
    for (const p of PANELS) if (p.shown) maxSteps = Math.max(maxSteps, p.ep.steps);
    scrub.max = String(maxSteps - 1);
    setFrame(Math.min(frame, maxSteps - 1));
  }

  function draw() {
    for (const p of PANELS) {
      if (!p.shown) continue;
      const k = Math.min(frame, p.ep.steps - 1);
      drawWorld(p, k); drawRisk(p, frame); drawInputs(p, frame); readout(p, k);
    }
    clock.textContent = "t = " + (frame * W.dt).toFixed(2) + " s   step " + frame + " / " + (maxSteps - 1);
    scrub.value = String(frame);
  }
  function setFrame(f) {
    frame = Math.max(0, Math.min(maxSteps - 1, Math.round(f)));
    draw();
  }
  function tick(now) {
    if (!playing) return;
    if (lastTime !== null) {
      carry += (now - lastTime) / 1000 / W.dt * Number(speedSel.value);
      const whole = Math.floor(carry);
      if (whole > 0) { carry -= whole; setFrame(frame + whole); }
      if (frame >= maxSteps - 1) { setPlaying(false); return; }
    }
    lastTime = now;
    requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    playing = on;
    playBtn.innerHTML = on ? "&#10074;&#10074;" : "&#9654;";
    lastTime = null; carry = 0;
    if (on) {
      if (frame >= maxSteps - 1) setFrame(0);
      requestAnimationFrame(tick);
    }
  }
  playBtn.addEventListener("click", function () { setPlaying(!playing); });
  document.getElementById("back").addEventListener("click", function () { setPlaying(false); setFrame(frame - 1); });
  document.getElementById("fwd").addEventListener("click", function () { setPlaying(false); setFrame(frame + 1); });
  scrub.addEventListener("input", function () { setFrame(Number(scrub.value)); });
  const sizeSel = document.getElementById("size");
  sizeSel.value = String(SCALE);
  sizeSel.addEventListener("change", function () { setScale(Number(sizeSel.value)); resizePanels(); draw(); });
  showPlan.addEventListener("change", draw);
  beliefOf.addEventListener("change", draw);
  document.addEventListener("keydown", function (ev) {
    if (ev.target && ev.target.tagName === "INPUT" && ev.target.type !== "checkbox") return;
    if (ev.key === " ") { ev.preventDefault(); setPlaying(!playing); }
    else if (ev.key === "ArrowLeft") { setPlaying(false); setFrame(frame - 1); }
    else if (ev.key === "ArrowRight") { setPlaying(false); setFrame(frame + 1); }
  });

  // ---- legend -------------------------------------------------------------------
  (function legend() {
    const el = document.getElementById("legend");
    const items = [["#8e44ad", "CEI pedestrian (agent 0, walks +y)"], ["#e67e22", "second CEI pedestrian (agent 1)"],
                   ["#d62728", "social forces robot"], ["#1f77b4", "learned robot"], ["#2ca02c", "risk-averse robot"],
                   [GREY, "trail after the agents pass"]];
    const kinds = new Set(EPISODES.map((e) => e.colours[1]));
    for (const it of items) {
      if (it[0] !== "#8e44ad" && it[0] !== GREY && !kinds.has(it[0])) continue;
      const s = document.createElement("span");
      s.innerHTML = '<span class="sw" style="background:' + it[0] + '"></span>';
      s.append(it[1]);
      el.append(s);
    }
    for (const c of COMP) {
      const s = document.createElement("span");
      s.innerHTML = '<span class="sw" style="background:' + rgba(c.col, 0.5) + '"></span>';
      s.append("belief: the other " + c.name);
      el.append(s);
    }
    const s = document.createElement("span");
    s.textContent = "bands: mean \u00B1 sd at the belief points, opacity by weight; dashed line with dots: the CEI " +
      "plan at the belief times; ring: arg max of risk_before";
    el.append(s);
    document.getElementById("subtitle").textContent = EPISODES.length + " episodes; " + DATA.generator +
      "; dt " + W.dt + " s; sidewalk " + W.width + " m x " + W.length + " m, drawn to scale";
  })();

  // ---- start, and the self-test -------------------------------------------------
  const hash = new URLSearchParams(location.hash.replace(/^#/, ""));
  if (hash.has("size") && Number(hash.get("size")) >= 10) {
    const v = String(Number(hash.get("size")));
    if (![...sizeSel.options].some((o) => o.value === v)) sizeSel.add(new Option(v + " px/m", v));
    sizeSel.value = v;
    setScale(Number(v));
    resizePanels();
  }
  if (hash.has("belief")) beliefOf.value = hash.get("belief");
  relayout();
  if (hash.has("frame")) setFrame(Number(hash.get("frame")));
  window.__salsaReadyMs = performance.now();
  document.body.dataset.ready = "1";
  if (hash.has("selftest")) selftest(hash.get("selftest"));

  function selftest(arg) {
    const report = {episodes: EPISODES.length, panels: document.querySelectorAll(".panel").length,
                    frames: EPISODES.map((e) => e.steps), max_frame: maxSteps - 1, ready_ms: window.__salsaReadyMs,
                    mapping: {left: MARGIN_X, top: TOP, scale: SCALE, xmax: XMAX, width: WORLD_W, height: WORLD_H}};
    const p = PANELS[0];
    const k = arg && /^\d+$/.test(arg) ? Math.min(Number(arg), p.ep.steps - 1) : Math.floor(p.ep.steps / 2);
    setFrame(k);
    const log = p.log;
    let hits = 0;
    const ctx = p.world, col = hexColour(p.ep.colours[0]);
    for (const q of log.plan) {
      const d = ctx.getImageData(Math.floor(q[0]), Math.floor(q[1]), 1, 1).data;
      if (Math.abs(d[0] - col[0]) + Math.abs(d[1] - col[1]) + Math.abs(d[2] - col[2]) < 60) ++hits;
    }
    report.check = {episode: 0, step: k, frame: frame, agent: log.agent, plan: log.plan, belief: log.belief,
                    plan_pixels_matching: hits, clock: clock.textContent};
    const target = Math.max(0, Math.min(maxSteps - 1, Math.floor((maxSteps - 1) / 3)));
    scrub.value = String(target);
    scrub.dispatchEvent(new Event("input"));
    report.scrub = {value: target, frame: frame, clock: clock.textContent, agent: PANELS[0].log.agent};
    document.getElementById("fwd").click();
    report.step_button = {frame: frame};
    report.errors = window.__salsaErrors.slice();
    document.getElementById("selftest").textContent = JSON.stringify(report);
    console.log("salsa-selftest done: " + report.episodes + " episodes, " + report.errors.length + " errors");
  }
  function hexColour(h) { return [parseInt(h.substr(1, 2), 16), parseInt(h.substr(3, 2), 16), parseInt(h.substr(5, 2), 16)]; }
})();
</script>
</body>
</html>
)SALSA";

}  // namespace

std::string replay_template() { return std::string(kHead) + kBody + kScript; }

}  // namespace salsa::cli
