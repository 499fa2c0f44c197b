// samplekit report: sortable tables and zoomable scatter plots. The page works without it:
// every figure and table is static markup; hover values are SVG <title>s.
(function () {
  "use strict";
  function value(cell) {
    var t = cell.getAttribute("data-v");
    if (t === null) t = cell.textContent;
    var m = t.replace(/\u2212/g, "-").match(/-?[0-9]+(\.[0-9]+)?(e-?[0-9]+)?/i);
    return m ? parseFloat(m[0]) : NaN;
  }
  document.querySelectorAll("table.sortable").forEach(function (table) {
    var rows = Array.prototype.slice.call(table.rows);
    var head = rows.shift();
    if (!head) return;
    Array.prototype.forEach.call(head.cells, function (th, col) {
      th.title = "sort by this column";
      th.style.cursor = "pointer";
      th.addEventListener("click", function () {
        var up = th.getAttribute("data-sort") !== "up";
        Array.prototype.forEach.call(head.cells, function (c) { c.removeAttribute("data-sort"); });
        th.setAttribute("data-sort", up ? "up" : "down");
        var keyed = rows.map(function (r, i) {
          var c = r.cells[col];
          return { row: r, i: i, v: c ? value(c) : NaN, s: c ? c.textContent : "" };
        });
        keyed.sort(function (a, b) {
          var d;
          if (isNaN(a.v) && isNaN(b.v)) d = a.s.localeCompare(b.s);
          else if (isNaN(a.v)) return 1;
          else if (isNaN(b.v)) return -1;
          else d = a.v - b.v;
          return (up ? d : -d) || a.i - b.i;
        });
        keyed.forEach(function (k) { k.row.parentNode.appendChild(k.row); });
      });
    });
  });
  document.querySelectorAll("svg[data-zoom]").forEach(function (svg) {
    var data = svg.querySelector("svg.data");
    var readout = svg.querySelector(".zoom-range");
    var r = svg.getAttribute("data-zoom").split(" ").map(Number);
    var W = data.width.baseVal.value, H = data.height.baseVal.value;
    var box = [0, 0, W, H];
    function show() {
      data.setAttribute("viewBox", box.join(" "));
      var x0 = r[0] + (r[1] - r[0]) * box[0] / W, x1 = r[0] + (r[1] - r[0]) * (box[0] + box[2]) / W;
      var y1 = r[3] - (r[3] - r[2]) * box[1] / H, y0 = r[3] - (r[3] - r[2]) * (box[1] + box[3]) / H;
      if (readout) readout.textContent = box[2] === W ? "wheel: zoom, drag: pan, double-click: reset"
        : "x " + x0.toFixed(4) + "\u2013" + x1.toFixed(4) + ", y " + y0.toFixed(4) + "\u2013" + y1.toFixed(4)
          + " (" + (W / box[2]).toFixed(1) + "\u00d7)";
    }
    function clamp() {
      box[2] = Math.min(W, Math.max(W / 256, box[2]));
      box[3] = box[2] * H / W;
      box[0] = Math.min(W - box[2], Math.max(0, box[0]));
      box[1] = Math.min(H - box[3], Math.max(0, box[1]));
    }
    function at(e) {
      var b = data.getBoundingClientRect();
      return [box[0] + (e.clientX - b.left) / b.width * box[2], box[1] + (e.clientY - b.top) / b.height * box[3]];
    }
    data.addEventListener("wheel", function (e) {
      e.preventDefault();
      var p = at(e), f = e.deltaY < 0 ? 0.8 : 1.25;
      box = [p[0] - (p[0] - box[0]) * f, p[1] - (p[1] - box[1]) * f, box[2] * f, box[3] * f];
      clamp(); show();
    }, { passive: false });
    var drag = null;
    data.addEventListener("mousedown", function (e) { drag = [e.clientX, e.clientY]; e.preventDefault(); });
    window.addEventListener("mouseup", function () { drag = null; });
    window.addEventListener("mousemove", function (e) {
      if (!drag) return;
      var b = data.getBoundingClientRect();
      box[0] -= (e.clientX - drag[0]) / b.width * box[2];
      box[1] -= (e.clientY - drag[1]) / b.height * box[3];
      drag = [e.clientX, e.clientY];
      clamp(); show();
    });
    data.addEventListener("dblclick", function () { box = [0, 0, W, H]; show(); });
  });
})();
