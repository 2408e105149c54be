// gaitopt pages: keep SVG text readable on narrow screens. A chart drawn
// in a fixed viewBox shrinks with its container (on a phone to less than
// half), and its text with it; each text gets a font size, in viewBox
// units, that renders at least MIN_PX screen pixels. Runs on load, on
// resize and whenever the page redraws an SVG.
(function () {
  'use strict';
  var MIN_PX = 10.5;
  function fit() {
    var texts = document.querySelectorAll('svg text');
    for (var i = 0; i < texts.length; i++) {
      var t = texts[i], m = t.getScreenCTM();
      if (!m) continue;
      var scale = Math.sqrt(Math.abs(m.a * m.d - m.b * m.c));
      if (!(scale > 0)) continue;
      var base = t.getAttribute('data-base-font-size');
      if (base === null) {
        base = String(parseFloat(getComputedStyle(t).fontSize) || 12);
        t.setAttribute('data-base-font-size', base);
      }
      var want = Math.max(+base, MIN_PX / scale);
      t.style.fontSize = want.toFixed(2) + 'px';
    }
  }
  var pending = false;
  function later() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(function () { pending = false; fit(); });
  }
  window.addEventListener('resize', later);
  window.addEventListener('load', later);
  new MutationObserver(function (records) {
    for (var i = 0; i < records.length; i++) {
      if (records[i].addedNodes.length) { later(); return; }
    }
  }).observe(document.documentElement, { childList: true, subtree: true });
  window.gaitoptLegible = fit;
})();
