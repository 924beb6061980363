// The three.js scene on the page's canvas: renderer, camera with orbit
// controls, lights, the mesh and its material (smooth shading's normals
// computed here when the server sent none), the ROI box with its two corner
// handles to drag; the camera aimed at the volume.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { DragControls } from "three/examples/jsm/controls/DragControls.js";

import { vertexNormals } from "./normals.js";
import { boxDiagonal, type Box, type Vec3 } from "./volume_space.js";


export interface SceneEvents {
  cameraChanged(position: Vec3, target: Vec3): void;
  handleDrag(corners: [Vec3, Vec3], done: boolean): void;  // an ROI handle moved; done: released
}

export class Scene {
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1e7);
  private readonly controls: OrbitControls;
  private readonly material = new THREE.MeshStandardMaterial({
    color: 0xd9c7a7, roughness: 0.6, metalness: 0.05, side: THREE.DoubleSide,
  });
  private mesh: THREE.Mesh | undefined;
  private readonly roiBox = new THREE.Box3Helper(new THREE.Box3(), 0x53b3ff);
  private readonly handles: THREE.Mesh[];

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

    this.controls.addEventListener("change", () => {
      this.render();
      events.cameraChanged(this.camera.position.toArray(), this.controls.target.toArray());
    });
    window.addEventListener("resize", () => this.render());
  }

  render() {
    this.fitCanvas();
    this.renderer.render(this.scene, this.camera);
  }

  // The drawing buffer and the camera's aspect follow the canvas's size.
  private fitCanvas() {
    const { clientWidth: w, clientHeight: h } = this.canvas;
    const ratio = this.renderer.getPixelRatio();
    if (this.canvas.width === Math.floor(w * ratio) && this.canvas.height === Math.floor(h * ratio)) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(1, h);
    this.camera.updateProjectionMatrix();
  }

  // Points the camera from `position` at `target` (the room's centre and a
  // view from the front-right above, by default), z up, its clipping planes
  // fitted to the room (the volume's box).
  aim(room: Box, position?: Vec3, target?: Vec3) {
    const center = new THREE.Vector3().fromArray(room.min).add(new THREE.Vector3().fromArray(room.max)).multiplyScalar(0.5);
    const size = boxDiagonal(room);
    this.controls.target.copy(target ? new THREE.Vector3().fromArray(target) : center);
    this.camera.position.copy(
      position ? new THREE.Vector3().fromArray(position) : center.add(new THREE.Vector3(0.45, -0.7, 0.5).multiplyScalar(size)),
    );
    this.camera.up.set(0, 0, 1);
    this.camera.near = size / 1000;
    this.camera.far = size * 100;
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
