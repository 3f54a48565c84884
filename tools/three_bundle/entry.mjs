// The parts of three.js that legforce's scene viewer (legforce/view/assets/viewer.js) uses,
// exposed as one global so that the page needs no module loader and opens from file://.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

window.LEGFORCE_THREE = { THREE, OrbitControls };
