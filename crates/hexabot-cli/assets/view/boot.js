// Served page only: load the vendored three.js and the pages' shared module, and start
// the page (app.js or robot.js) against the server's API.
import * as THREE from '/assets/three.module.min.js';
import * as view from '/assets/common.js';
window.hexabotStart(THREE, view, null);
