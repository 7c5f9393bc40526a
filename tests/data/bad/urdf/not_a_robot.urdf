<?xml version="1.0"?>
<scene><box/></scene>
