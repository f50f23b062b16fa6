<?xml version="1.0"?>
<html><body><p>This is XML, but not MJCF.</p></body></html>
