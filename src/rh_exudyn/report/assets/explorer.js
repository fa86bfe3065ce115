// Response-surface explorer of report.html: evaluates the surfaces exported by
// rh_exudyn.study.explore (Explorer.to_dict) on the sliders' natural values.
// coded = (value * display_scale - mid) / half_range; y = sum coef * prod coded^power.
(function () {
  "use strict";
  var node = document.getElementById("explorer-model");
  if (!node) { return; }
  var model = JSON.parse(node.textContent);
  var COMBINED = "";

  function slider(name) {
    return document.querySelector('input[type="range"][data-factor="' + name + '"]');
  }

  function codedPoint() {
    var point = {};
    model.factors.forEach(function (f) {
      var v = parseFloat(slider(f.name).value);
      point[f.name] = (v * f.display_scale - f.mid) / f.half_range;
    });
    return point;
  }

  function surfaceValue(surface, point) {
    var total = 0.0;
    surface.terms.forEach(function (t) {
      var prod = t.coef;
      for (var i = 0; i < t.factors.length; i++) {
        prod *= Math.pow(point[t.factors[i]], t.powers[i]);
      }
      total += prod;
    });
    return total;
  }

  function combine(values) {
    var n = values.length, mean = 0.0, i;
    for (i = 0; i < n; i++) { mean += values[i]; }
    mean /= n;
    if (model.robust.mode === "worst") { return Math.min.apply(null, values); }
    if (model.robust.mode === "mean-kstd") {
      var ss = 0.0;
      for (i = 0; i < n; i++) { ss += (values[i] - mean) * (values[i] - mean); }
      return mean - model.robust.k * Math.sqrt(ss / n);
    }
    return mean;
  }

  function predict(noise) {
    var point = codedPoint(), out = {};
    var levels = model.noise.levels.filter(function (lv) { return noise === COMBINED || lv.name === noise; });
    Object.keys(model.surfaces).forEach(function (r) {
      var values = levels.map(function (lv) {
        var p = Object.assign({}, point);
        p[model.noise.name] = lv.coded;
        return surfaceValue(model.surfaces[r], p);
      });
      out[r] = noise === COMBINED ? combine(values) : values[0];
    });
    return out;
  }

  function fmt(v) {
    return Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toPrecision(6) : String(+v.toFixed(4));
  }

  function update() {
    model.factors.forEach(function (f) {
      var out = document.querySelector('[data-factor-value="' + f.name + '"]');
      if (out) { out.textContent = fmt(parseFloat(slider(f.name).value)) + (f.unit ? " " + f.unit : ""); }
    });
    var noise = document.querySelector("select[data-noise]").value;
    var values = predict(noise);
    Object.keys(values).forEach(function (r) {
      var cell = document.querySelector('[data-response="' + r + '"]');
      if (cell) {
        cell.textContent = values[r].toFixed(6);
        cell.setAttribute("data-value", String(values[r]));
      }
    });
  }

  // set the sliders to coded values (clamped into the fitted range); say which were clamped
  function setCoded(coded, what) {
    var clamped = [];
    model.factors.forEach(function (f) {
      var c = coded[f.name] === undefined ? 0.0 : coded[f.name];
      var v = (f.mid + c * f.half_range) / f.display_scale;
      if (c < f.coded_low || c > f.coded_high) {
        clamped.push(f.name + (f.label ? " (" + f.label + ")" : "") + " " + fmt(v) + (f.unit ? " " + f.unit : "") +
                     ", coded " + c.toFixed(2) + "; fitted range " + fmt(f.low) + " .. " + fmt(f.high) +
                     (f.unit ? " " + f.unit : ""));
        c = Math.min(Math.max(c, f.coded_low), f.coded_high);
        v = (f.mid + c * f.half_range) / f.display_scale;
      }
      slider(f.name).value = String(v);
    });
    var note = document.getElementById("clamp-note");
    if (clamped.length) {
      note.textContent = "The " + what + " lies outside the range the surfaces were fitted on: " +
        clamped.join("; ") + ". The slider is clamped to the nearest end and the predictions are there.";
      note.hidden = false;
    } else {
      note.textContent = "";
      note.hidden = true;
    }
    update();
  }

  document.querySelectorAll('input[type="range"][data-factor]').forEach(function (el) {
    el.addEventListener("input", update);
    el.addEventListener("change", update);
  });
  document.querySelector("select[data-noise]").addEventListener("change", update);
  var base = document.querySelector('button[data-set="baseline"]');
  base.addEventListener("click", function () { setCoded(model.baseline.coded, "car (baseline)"); });
  var rec = document.querySelector('button[data-set="recommendation"]');
  if (model.recommendation) {
    rec.addEventListener("click", function () { setCoded(model.recommendation.coded, "recommendation"); });
  }
  window.rhExplorer = { predict: predict, update: update, model: model };
  setCoded(model.baseline.coded, "car (baseline)");
})();
