// Served page only: load the vendored three.js and start the app against the server's API.
import * as THREE from '/assets/three.module.min.js';
window.hexabotStart(THREE, window.hexabotServerBackend());
