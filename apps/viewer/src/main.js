// The viewer's entry point (docs/viewer.md): reads the page's data and starts the viewer.
import * as THREE from 'three';

const root = document.getElementById('m2r-root') || document.body;
root.textContent = `m2r viewer (three.js r${THREE.REVISION})`;
document.documentElement.dataset.m2rReady = '1';
