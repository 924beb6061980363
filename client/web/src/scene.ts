// The three.js scene on the page's canvas: renderer, camera with orbit
// controls, lights, the mesh and its material (smooth shading's normals
// computed here when the server sent none), the ROI box with its two corner
// handles to drag; the camera framed on a box (framing.ts) and kept framed
// through resizes until the user moves it.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { DragControls } from "three/examples/jsm/controls/DragControls.js";

import { boxDiagonal, fitBox, type Box, type Vec3 } from "./framing.js";
import { vertexNormals } from "./normals.js";

const FOV = 40;                         // vertical, degrees
const VIEW_DIRECTION: Vec3 = [0.45, -0.7, 0.5];  // from the front-right above, z up
const MARGIN = 0.06;                    // of each half of the view, kept free around a framed box

export interface SceneEvents {
  userCamera(position: Vec3, target: Vec3): void;  // the user moved the camera (orbit, pan, zoom)
  handleDrag(corners: [Vec3, Vec3], done: boolean): void;  // an ROI handle moved; done: released
}

export class Scene {
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(FOV, 1, 0.01, 1e7);
  private readonly controls: OrbitControls;
  private readonly material = new THREE.MeshStandardMaterial({
    color: 0xd9c7a7, roughness: 0.6, metalness: 0.05, side: THREE.DoubleSide,
  });
  private mesh: THREE.Mesh | undefined;
  private readonly roiBox = new THREE.Box3Helper(new THREE.Box3(), 0x53b3ff);
  private readonly handles: THREE.Mesh[];
  // The box the camera is framed on while the user has not moved it (kept
  // framed on resizes), else undefined.
  private framed: { box: Box; room: Box } | undefined;
  private userMoving = false;

  constructor(private readonly canvas: HTMLCanvasElement, events: SceneEvents) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene.background = new THREE.Color(0x20242b);
    this.controls = new OrbitControls(this.camera, canvas);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    this.camera.add(sun);
    sun.position.set(1, 1, 2);
    this.scene.add(this.camera);

    this.roiBox.visible = false;
    this.scene.add(this.roiBox);
    // Drawn over the surface, so that they can always be grabbed.
    (this.roiBox.material as THREE.Material).depthTest = false;
    this.roiBox.renderOrder = 1;
    const handleGeometry = new THREE.SphereGeometry(1, 16, 12);
    this.handles = [0, 1].map(
      () => new THREE.Mesh(handleGeometry, new THREE.MeshBasicMaterial({ color: 0x53b3ff, depthTest: false })),
    );
    for (const h of this.handles) {
      h.visible = false;
      h.renderOrder = 2;
      this.scene.add(h);
    }
    const corners = () => this.handles.map((h) => h.position.toArray()) as [Vec3, Vec3];
    const drag = new DragControls(this.handles, this.camera, canvas);
    drag.addEventListener("dragstart", () => (this.controls.enabled = false));
    drag.addEventListener("drag", () => events.handleDrag(corners(), false));
    drag.addEventListener("dragend", () => {
      this.controls.enabled = true;
      events.handleDrag(corners(), true);
    });

    // A change between the controls' start and end is the user's; the
    // others are this class's own (framing, placing).
    this.controls.addEventListener("start", () => (this.userMoving = true));
    this.controls.addEventListener("end", () => (this.userMoving = false));
    this.controls.addEventListener("change", () => {
      if (this.userMoving) {
        this.framed = undefined;
        events.userCamera(this.camera.position.toArray(), this.controls.target.toArray());
      }
      this.render();
    });
    window.addEventListener("resize", () => this.render());
  }

  render() {
    this.fitCanvas();
    this.renderer.render(this.scene, this.camera);
  }

  // The drawing buffer and the camera's aspect follow the canvas's size; a
  // framed camera is framed again for the new aspect.
  private fitCanvas() {
    const { clientWidth: w, clientHeight: h } = this.canvas;
    const ratio = this.renderer.getPixelRatio();
    if (this.canvas.width === Math.floor(w * ratio) && this.canvas.height === Math.floor(h * ratio)) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(1, h);
    this.camera.updateProjectionMatrix();
    this.aimFramed();
  }

  // Frames `box` (from the default view direction, every corner in view
  // with a margin) and keeps it framed until the user moves the camera.
  // `room` (the volume's box, holding everything drawn) sets the clipping
  // planes.
  frame(box: Box, room: Box) {
    this.fitCanvas();
    this.framed = { box, room };
    this.aimFramed();
  }

  private aimFramed() {
    if (!this.framed) return;
    const { box, room } = this.framed;
    const fit = fitBox(box, {
      fovY: this.camera.fov, aspect: this.camera.aspect, direction: VIEW_DIRECTION, up: [0, 0, 1], margin: MARGIN,
    });
    this.aim(fit.position, fit.target, box, room);
  }

  // Puts the camera at `position` looking at `target` (a view the user chose).
  place(position: Vec3, target: Vec3, room: Box) {
    this.framed = undefined;
    this.aim(position, target, room, room);
  }

  // The clipping planes fitted to what is looked at (`box`) and to the
  // room: near enough for the smaller, far enough for the larger seen from
  // far off (zoomed out), and from the camera.
  private aim(position: Vec3, target: Vec3, box: Box, room: Box) {
    const size = Math.max(boxDiagonal(box), boxDiagonal(room)) || 1;
    this.controls.target.fromArray(target);
    this.camera.position.fromArray(position);
    this.camera.up.set(0, 0, 1);
    this.camera.near = (Math.min(boxDiagonal(box), boxDiagonal(room)) || size) / 1000;
    this.camera.far = Math.max(size * 100, this.camera.position.distanceTo(this.controls.target) + size);
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  // The mesh drawn (undefined: none).
  setGeometry(geometry: THREE.BufferGeometry | undefined) {
    if (!geometry) {
      if (this.mesh) {
        this.scene.remove(this.mesh);
        this.mesh.geometry.dispose();
        this.mesh = undefined;
      }
      return;
    }
    this.addNormals(geometry);
    if (this.mesh) {
      this.mesh.geometry.dispose();
      this.mesh.geometry = geometry;
    } else {
      this.mesh = new THREE.Mesh(geometry, this.material);
      this.scene.add(this.mesh);
    }
  }

  get hasMesh() {
    return this.mesh !== undefined;
  }

  // Whether the camera is still framed (the user has not moved it).
  get framing() {
    return this.framed !== undefined;
  }

  setStyle(style: { wireframe: boolean; flat: boolean }) {
    this.material.wireframe = style.wireframe;
    this.material.flatShading = style.flat;
    this.material.needsUpdate = true;
    if (this.mesh) this.addNormals(this.mesh.geometry);
  }

  // Smooth shading's normals (src/normals.ts), when the server sent none.
  private addNormals(geometry: THREE.BufferGeometry) {
    if (this.material.flatShading || geometry.getAttribute("normal") || !geometry.index) return;
    const position = geometry.getAttribute("position").array as Float32Array;
    geometry.setAttribute("normal", new THREE.BufferAttribute(vertexNormals(position, geometry.index.array), 3));
  }

  // The ROI box between world corners (undefined: hidden), its handles
  // spheres of `handleRadius`.
  showRoi(corners: [Vec3, Vec3] | undefined, handleRadius: number) {
    const on = corners !== undefined;
    this.roiBox.visible = on;
    for (const h of this.handles) h.visible = on;
    if (!corners) return;
    this.roiBox.box.set(new THREE.Vector3(...corners[0]), new THREE.Vector3(...corners[1]));
    this.handles[0].position.copy(this.roiBox.box.min);
    this.handles[1].position.copy(this.roiBox.box.max);
    for (const h of this.handles) h.scale.setScalar(handleRadius);
  }

  // The handles' positions on the page in CSS pixels.
  handlesOnPage(): number[][] {
    const r = this.canvas.getBoundingClientRect();
    return this.handles.map((h) => {
      const p = h.position.clone().project(this.camera);
      return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
    });
  }
}
